# scripts/pinocchio/models.sh -- the models of compare-pinocchio.sh and callgrind-compare.sh,
# sourced by both (needs ROOT, the repo, and ROBOTS, example-robot-data's robots/ folder of
# the venv scripts/pinocchio/build.sh uses).
# One entry a model: name|URDF|frame|locked joints (comma-separated)|root (fixed|free-flyer).
# panda and ur5 are the repo's examples/urdf/ copies (the panda's fingers locked); xarm7,
# talos_reduced (32 DoF) and the G1 with hands (43 DoF) are example-robot-data 6.0.0's URDFs
# (PyPI); `_ff` = the same robot on a free-flyer root.
# shellcheck disable=SC2034
PANDA_FINGERS="panda_finger_joint1,panda_finger_joint2"
# shellcheck disable=SC2034
ALL_MODELS=(
  "panda|$ROOT/examples/urdf/panda.urdf|panda_hand_tcp|$PANDA_FINGERS|fixed"
  "ur5|$ROOT/examples/urdf/ur5_robot.urdf|tool0||fixed"
  "xarm7|$ROBOTS/xarm_description/urdf/xarm7.urdf|link_eef||fixed"
  "talos_reduced|$ROBOTS/talos_data/robots/talos_reduced.urdf|arm_left_7_link||fixed"
  "g1_hands|$ROBOTS/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf|left_hand_palm_link||fixed"
  "panda_ff|$ROOT/examples/urdf/panda.urdf|panda_hand_tcp|$PANDA_FINGERS|free-flyer"
  "talos_reduced_ff|$ROBOTS/talos_data/robots/talos_reduced.urdf|arm_left_7_link||free-flyer"
  "g1_hands_ff|$ROBOTS/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf|left_hand_palm_link||free-flyer"
)

# select_models "names..." -> SELECTED (all when empty); exits 2 on an unknown name
select_models() {
  SELECTED=()
  local e n
  for n in $1; do
    printf '%s\n' "${ALL_MODELS[@]%%|*}" | grep -qx "$n" \
      || { echo "unknown model '$n' (known: $(printf '%s ' "${ALL_MODELS[@]%%|*}"))" >&2; exit 2; }
  done
  for e in "${ALL_MODELS[@]}"; do
    n="${e%%|*}"
    if [ -z "$1" ] || [[ " $1 " == *" $n "* ]]; then SELECTED+=("$e"); fi
  done
}
