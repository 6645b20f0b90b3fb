#!/usr/bin/env python3
"""summarize.py OUT [BUILD ...] -- the markdown table of scripts/compare-pinocchio.sh.

Reads OUT/{pinocchio,nullspace}_<build>.txt, lines "<round> <model> <dof> <kernel> <ns>",
and OUT/machine.txt. Per (model, kernel, build) and per round, ratio = ours / Pinocchio; the
table shows the median ns of each side over rounds, the median of the per-round ratios, and
their spread (min-max over rounds), and the ratio of the two sides' best batches over all
rounds (from the "#   kernel: min X" comments, kept as "kernel:min" lines). Lines after the table list every ratio above 0.7 (the
issue's target) and any model whose dof differs between the two sides.
"""
import collections
import os
import statistics
import sys

TARGET = 0.7
# the same work under different names: (Pinocchio's key) -> (our kernel, label)
RENAMES = {
    "constraint_dynamics": ("constrained_fd_full", "constrained_fd_full (vs constraint_dynamics)"),
    "pv": ("constrained_fd_full", "constrained_fd_full (vs pv)"),
}
TASKPRIO = ("eigen_taskprio", "tp2_cod_fixed")  # -> panda priority_2task


def load(path):
    """{(model, kernel): {round: ns}}, {model: dof}, order of first appearance."""
    d = collections.defaultdict(dict)
    dofs, order = {}, []
    if not os.path.exists(path):
        return d, dofs, order
    for line in open(path):
        p = line.split()
        if len(p) != 5:
            continue
        rnd, model, dof, kernel, ns = p
        key = (model, kernel)
        if key not in d and not kernel.endswith(":min"):
            order.append(key)
        d[key][rnd] = float(ns)
        dofs[model] = dof
    return d, dofs, order


def main():
    out = sys.argv[1]
    builds = sys.argv[2:] or ["native", "portable"]
    pin, ours = {}, {}
    order, pdofs, odofs = [], {}, {}
    for b in builds:
        pin[b], pd, po = load(os.path.join(out, f"pinocchio_{b}.txt"))
        ours[b], od, _ = load(os.path.join(out, f"nullspace_{b}.txt"))
        pdofs.update(pd)
        odofs.update(od)
        order += [k for k in po if k not in order]
    taskprio_model = next((m for m, _ in order if m == "panda"), "panda")

    rows, above = [], []
    for pkey in order:
        model, kernel = pkey
        label = kernel
        okey = pkey
        if kernel in RENAMES:
            okey = (model, RENAMES[kernel][0])
            label = RENAMES[kernel][1]
        elif pkey == TASKPRIO:
            okey = (taskprio_model, "priority_2task")
            model, label = taskprio_model, "priority_2task (vs Eigen tp2_cod_fixed)"
        cells, any_pair = [], False
        for b in builds:
            p, o = pin[b].get(pkey, {}), ours[b].get(okey, {})
            common = sorted(set(p) & set(o))
            if not common:
                cells += ["", "", "", "", ""]
                continue
            any_pair = True
            ratios = [o[r] / p[r] for r in common]
            med = statistics.median(ratios)
            pm = pin[b].get((pkey[0], pkey[1] + ":min"), {})
            om = ours[b].get((okey[0], okey[1] + ":min"), {})
            best = f"{min(om.values()) / min(pm.values()):.2f}" if pm and om else ""
            cells += [
                f"{statistics.median(p.values()):.1f}",
                f"{statistics.median(o.values()):.1f}",
                f"**{med:.2f}**",
                f"{min(ratios):.2f}–{max(ratios):.2f}",
                best,
            ]
            if med > TARGET:
                above.append(f"{model} {label} {b}: {med:.2f} ({min(ratios):.2f}–{max(ratios):.2f})")
        if any_pair:
            dof = pdofs.get(pkey[0], "?")
            rows.append(f"| {model} | {dof} | {label} | " + " | ".join(cells) + " |")

    if os.path.exists(os.path.join(out, "machine.txt")):
        for line in open(os.path.join(out, "machine.txt")):
            print(f"- {line.strip()}")
        print()
    head = "| model | dof | kernel |"
    rule = "|---|---|---|"
    for b in builds:
        pb = "generic" if b == "portable" else b
        head += f" Pinocchio {pb} ns | nullspace {b} ns | ratio {b} | spread | best-batch ratio |"
        rule += "---|---|---|---|---|"
    print(head)
    print(rule)
    print("\n".join(rows))
    print()
    print(f"Above {TARGET}× ({len(above)}):" + ("" if above else " none"))
    for a in above:
        print(f"- {a}")
    bad = [m for m in pdofs if m in odofs and pdofs[m] != odofs[m]]
    for m in bad:
        print(f"- WARNING: {m} has {pdofs[m]} dof in Pinocchio, {odofs[m]} in nullspace")


if __name__ == "__main__":
    main()
