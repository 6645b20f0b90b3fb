// driver.cpp -- nullspace's own Pinocchio driver: times, counts and batches the same kernels
// `nullspace bench` times, on the same models (fixed or free-flyer base, locked joints, a
// chosen frame), so that the two libraries' lines can be put side by side.
//
// Build: scripts/pinocchio/build.sh (header-only Pinocchio 4.1 from the `pin` wheel, native
// and generic variants, into $BENCH_HOME/build/pin_driver_{native,generic}).
//
// Usage:
//   pin_driver --urdf X [--name N] [--root fixed|free-flyer] [--lock j1,j2] [--frame F]
//              [--only a,b] [--samples S] [--seed SEED]  MODE
// MODE (one of):
//   --time [--batches B] [--batch-ms MS]   (the default)
//       one line per kernel, "<model> <dof> <kernel> <median_ns>", as `nullspace bench`:
//       S random states cycled, every case calibrated to a batch of ~MS ms, batch b of every
//       case before batch b+1 of any case (interleaved), median over B batches of
//       (batch time / calls); '#' lines are comments (min/max, model, checks).
//   --calls N        exactly N calls of the ONE kernel named by --only (states precomputed,
//       cycled), nothing timed: run it under `valgrind --tool=callgrind` with N and 2N and
//       take the difference over N for instructions per call (set-up cancels).
//   --batch N [--rounds R] [--threads 1,2]
//       throughput over N states of rnea, aba and crba: a plain single-state loop over one
//       Data, and Pinocchio's `pinocchio/algorithm/parallel` (rneaInParallel/abaInParallel
//       with a ModelPool, OpenMP) at each thread count; crba has no parallel entry point in
//       Pinocchio, so its "pool" line is an OpenMP loop over the pool's Datas written here.
//       Lines "<model> <dof> <kernel>_batch_<loop|pool_tK> <states_per_s>", the median of R
//       rounds (the variants interleaved within each round).
//   --info           build information only.
//
// Kernels (what one call does; `nullspace bench --help` lists our side's):
//   fk                  forwardKinematics(q)
//   fk_frames           forwardKinematics(q) + updateFramePlacements
//   jacobians           computeJointJacobians(q)
//   frame_jacobian      computeJointJacobians(q) + getFrameJacobian(F, LOCAL_WORLD_ALIGNED)
//   rnea                rnea(q, v, a)
//   crba                crba(q)  (upper triangle only; ours fills both)
//   nle                 nonLinearEffects(q, v)
//   gravity             computeGeneralizedGravity(q)
//   aba                 aba(q, v, tau)
//   minv                computeMinverse(q)  (upper triangle only)
//   coriolis_matrix     computeCoriolisMatrix(q, v)
//   constrained_fd_full computeAllTerms(q, v) + getFrameJacobian + classical acceleration of
//                       F + the KKT forwardDynamics(tau, J, gamma), J = F's 3 position rows
//   constraint_dynamics constraintDynamics with one CONTACT_3D at F (Pinocchio's maintained API)
//   pv                  pv (Popov-Vereshchagin, the articulated-body constrained dynamics) with
//                       the same contact and the default settings (mu = 0, one iteration: an
//                       exact 3x3 solve); the '# check' line compares its ddq with the above
//
// States: q = integrate(neutral, pi * U(-1, 1)^nv), then every 1-dof joint with finite limits
// drawn uniformly within them (a free-flyer's base gets a random pose); v, a ~ U(-1, 1),
// tau ~ 10 U(-1, 1), from a fixed seed.

#include <pinocchio/parsers/urdf.hpp>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/contact-dynamics.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/constraints.hpp>
#include <pinocchio/algorithm/pv.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/parallel/rnea.hpp>
#include <pinocchio/algorithm/parallel/aba.hpp>
#include <pinocchio/multibody/pool.hpp>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace pin = pinocchio;
typedef Eigen::Ref<const Eigen::VectorXd> CRef;
typedef std::chrono::steady_clock Clock;

template<class T>
static inline void escape(T const & x)
{
  asm volatile("" : : "r"(&x) : "memory");
}

static std::vector<std::string> split(const std::string & s)
{
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty())
      out.push_back(item);
  return out;
}

static const char * KERNELS[] = {"fk",   "fk_frames", "jacobians", "frame_jacobian",
                                 "rnea", "crba",      "nle",       "gravity",
                                 "aba",  "minv",      "coriolis_matrix",
                                 "constrained_fd_full", "constraint_dynamics", "pv"};

struct Opts
{
  std::string urdf, name, frame, root = "fixed", mode = "time";
  std::vector<std::string> lock, only;
  std::vector<int> threads = {1, 2};
  int samples = 1000, batches = 11, rounds = 5;
  double batch_ms = 50.0;
  long calls = 0, batch = 0;
  unsigned long seed = 42;
};

static double median(std::vector<double> p)
{
  std::sort(p.begin(), p.end());
  const size_t m = p.size();
  return m == 0 ? 0.0 : (m % 2) ? p[m / 2] : 0.5 * (p[m / 2 - 1] + p[m / 2]);
}

static void print_build_info()
{
  std::printf("# pinocchio %s, eigen %d.%d.%d, EIGEN_MAX_ALIGN_BYTES=%d, simd: %s, openmp %d\n",
              PINOCCHIO_VERSION, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION,
              (int)EIGEN_MAX_ALIGN_BYTES, Eigen::SimdInstructionSetsInUse(), _OPENMP);
#ifdef DRIVER_FLAGS
  std::printf("# flags: %s\n", DRIVER_FLAGS);
#endif
}

[[noreturn]] static void die(const std::string & msg)
{
  std::fprintf(stderr, "pin_driver: %s\n", msg.c_str());
  std::exit(2);
}

static Opts parse(int argc, char ** argv)
{
  Opts o;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc)
        die("missing value for " + a);
      return argv[++i];
    };
    auto num = [&](const std::string & v) -> long {
      char * end = nullptr;
      const long x = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || x < 1)
        die(a + ": expected a positive integer, got '" + v + "'");
      return x;
    };
    if (a == "--urdf")
      o.urdf = next();
    else if (a == "--name")
      o.name = next();
    else if (a == "--root")
      o.root = next();
    else if (a == "--frame")
      o.frame = next();
    else if (a == "--lock")
      o.lock = split(next());
    else if (a == "--only")
      o.only = split(next());
    else if (a == "--samples")
      o.samples = (int)num(next());
    else if (a == "--batches")
      o.batches = (int)num(next());
    else if (a == "--rounds")
      o.rounds = (int)num(next());
    else if (a == "--batch-ms")
    {
      o.batch_ms = std::atof(next().c_str());
      if (!(o.batch_ms > 0))
        die("--batch-ms: expected a positive number");
    }
    else if (a == "--seed")
      o.seed = (unsigned long)num(next());
    else if (a == "--threads")
    {
      o.threads.clear();
      for (const auto & t : split(next()))
        o.threads.push_back((int)num(t));
    }
    else if (a == "--time")
      o.mode = "time";
    else if (a == "--calls")
    {
      o.mode = "calls";
      o.calls = num(next());
    }
    else if (a == "--batch")
    {
      o.mode = "batch";
      o.batch = num(next());
    }
    else if (a == "--info")
      o.mode = "info";
    else
      die("unknown argument " + a + " (see the header of scripts/pinocchio/driver.cpp)");
  }
  if (o.root != "fixed" && o.root != "free-flyer")
    die("--root: expected fixed or free-flyer, got '" + o.root + "'");
  for (const auto & k : o.only)
    if (std::find_if(std::begin(KERNELS), std::end(KERNELS),
                     [&](const char * n) { return k == n; })
        == std::end(KERNELS))
      die("--only: unknown kernel '" + k + "'");
  if (o.mode == "calls" && o.only.size() != 1)
    die("--calls N needs exactly one kernel in --only");
  return o;
}

static bool selected(const Opts & o, const std::string & k)
{
  return o.only.empty() || std::find(o.only.begin(), o.only.end(), k) != o.only.end();
}

// The model: URDF (fixed base or a free-flyer root), the --lock joints fixed at neutral.
static pin::Model load_model(const Opts & o)
{
  pin::Model full;
  if (o.root == "free-flyer")
    pin::urdf::buildModel(o.urdf, pin::JointModelFreeFlyer(), full);
  else
    pin::urdf::buildModel(o.urdf, full);
  std::vector<pin::JointIndex> to_lock;
  for (const auto & jn : o.lock)
  {
    if (!full.existJointName(jn))
      die("--lock: no joint named " + jn + " in " + o.urdf);
    to_lock.push_back(full.getJointId(jn));
  }
  if (to_lock.empty())
    return full;
  return pin::buildReducedModel(full, to_lock, pin::neutral(full));
}

struct States
{
  std::vector<Eigen::VectorXd> q, v, a, tau;
};

static States random_states(const pin::Model & model, int n, unsigned long seed)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  States s;
  const Eigen::VectorXd q0 = pin::neutral(model);
  for (int k = 0; k < n; ++k)
  {
    Eigen::VectorXd dq(model.nv);
    for (int i = 0; i < model.nv; ++i)
      dq[i] = M_PI * U(rng);
    Eigen::VectorXd q = pin::integrate(model, q0, dq);
    for (pin::JointIndex j = 1; j < (pin::JointIndex)model.njoints; ++j)
    {
      if (model.joints[j].nq() != 1)
        continue;
      const int iq = model.joints[j].idx_q();
      const double lo = model.lowerPositionLimit[iq], hi = model.upperPositionLimit[iq];
      if (std::isfinite(lo) && std::isfinite(hi) && hi > lo && hi - lo < 100.0)
        q[iq] = lo + (hi - lo) * 0.5 * (U(rng) + 1.0);
    }
    Eigen::VectorXd v(model.nv), a(model.nv), tau(model.nv);
    for (int i = 0; i < model.nv; ++i)
    {
      v[i] = U(rng);
      a[i] = U(rng);
      tau[i] = 10.0 * U(rng);
    }
    s.q.push_back(q);
    s.v.push_back(v);
    s.a.push_back(a);
    s.tau.push_back(tau);
  }
  return s;
}

// A kernel case: run(n) makes n calls cycling through the states and returns seconds.
struct Case
{
  std::string name;
  std::function<double(long)> run;
  long n = 1;
  std::vector<double> per;
};

template<class F>
static Case make_case(const std::string & name, F f, int N)
{
  Case c;
  c.name = name;
  c.run = [f, N](long n) mutable {
    int k = 0;
    const auto t0 = Clock::now();
    for (long i = 0; i < n; ++i)
    {
      f(k);
      if (++k == N)
        k = 0;
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  return c;
}

// Everything one kernel call needs besides the states: Datas, the frame, J/gamma buffers, the
// contact constraint. Cases capture it by reference.
struct Work
{
  const pin::Model & model;
  pin::FrameIndex fid;
  pin::Data data, data_cd, data_pv;
  pin::Data::Matrix6x J6;
  Eigen::MatrixXd Jc;
  Eigen::VectorXd gc;
  pin::RigidConstraintModelVector cmodels;
  pin::RigidConstraintDataVector cdatas;
  // pv takes the newer constraint models (Pinocchio 4.1's pv does not compile with the Rigid ones)
  std::vector<pin::PointAnchorConstraintModel,
              Eigen::aligned_allocator<pin::PointAnchorConstraintModel>> pv_models;
  std::vector<pin::PointAnchorConstraintData,
              Eigen::aligned_allocator<pin::PointAnchorConstraintData>> pv_datas;
  pin::ProximalSettings prox, prox_pv;
  explicit Work(const pin::Model & m, pin::FrameIndex f)
  : model(m)
  , fid(f)
  , data(m)
  , data_cd(m)
  , data_pv(m)
  , J6(pin::Data::Matrix6x::Zero(6, m.nv))
  , Jc(3, m.nv)
  , gc(3)
  {
    const pin::Frame & frame = m.frames[f];
    cmodels.push_back(pin::RigidConstraintModel(pin::CONTACT_3D, m, frame.parentJoint,
                                                frame.placement, pin::LOCAL_WORLD_ALIGNED));
    cdatas.push_back(pin::RigidConstraintData(cmodels[0]));
    pin::initConstraintDynamics(m, data_cd, cmodels, cdatas);
    pv_models.push_back(pin::PointAnchorConstraintModel(m, frame.parentJoint, frame.placement));
    pv_datas.push_back(pin::PointAnchorConstraintData(pv_models[0]));
    pin::initPvSolver(m, data_pv, pv_models);
  }
};

// The cases selected by --only, in KERNELS order.
static std::vector<Case> build_cases(const Opts & o, Work & w, const States & s)
{
  const pin::Model & model = w.model;
  pin::Data & data = w.data;
  const int N = (int)s.q.size();
  std::vector<Case> cases;
#define CASE(NAME, ...)                                                                      \
  if (selected(o, NAME))                                                                     \
    cases.push_back(make_case(NAME, [&](int k) { __VA_ARGS__; }, N));
  CASE("fk", pin::forwardKinematics(model, data, CRef(s.q[k])); escape(data));
  CASE("fk_frames", pin::forwardKinematics(model, data, CRef(s.q[k]));
       pin::updateFramePlacements(model, data); escape(data));
  CASE("jacobians", pin::computeJointJacobians(model, data, CRef(s.q[k])); escape(data));
  CASE("frame_jacobian", pin::computeJointJacobians(model, data, CRef(s.q[k]));
       pin::getFrameJacobian(model, data, w.fid, pin::LOCAL_WORLD_ALIGNED, w.J6); escape(w.J6));
  CASE("rnea", pin::rnea(model, data, CRef(s.q[k]), CRef(s.v[k]), CRef(s.a[k])); escape(data));
  CASE("crba", pin::crba(model, data, CRef(s.q[k])); escape(data));
  CASE("nle", pin::nonLinearEffects(model, data, CRef(s.q[k]), CRef(s.v[k])); escape(data));
  CASE("gravity", pin::computeGeneralizedGravity(model, data, CRef(s.q[k])); escape(data));
  CASE("aba", pin::aba(model, data, CRef(s.q[k]), CRef(s.v[k]), CRef(s.tau[k])); escape(data));
  CASE("minv", pin::computeMinverse(model, data, CRef(s.q[k])); escape(data));
  CASE("coriolis_matrix", pin::computeCoriolisMatrix(model, data, CRef(s.q[k]), CRef(s.v[k]));
       escape(data));
  CASE("constrained_fd_full", pin::computeAllTerms(model, data, CRef(s.q[k]), CRef(s.v[k]));
       pin::getFrameJacobian(model, data, w.fid, pin::LOCAL_WORLD_ALIGNED, w.J6);
       w.Jc = w.J6.topRows<3>();
       w.gc = pin::getFrameClassicalAcceleration(model, data, w.fid, pin::LOCAL_WORLD_ALIGNED)
                .linear();
       pin::forwardDynamics(model, data, CRef(s.tau[k]), w.Jc, w.gc); escape(data));
  CASE("constraint_dynamics",
       pin::constraintDynamics(model, w.data_cd, s.q[k], s.v[k], s.tau[k], w.cmodels, w.cdatas,
                               w.prox);
       escape(w.data_cd));
  CASE("pv",
       pin::pv(model, w.data_pv, s.q[k], s.v[k], s.tau[k], w.pv_models, w.pv_datas, w.prox_pv);
       escape(w.data_pv));
#undef CASE
  return cases;
}

// Cheap consistency checks, printed as a comment: M a + nle = rnea, aba(rnea(a)) = a,
// Minv M = I.
static void checks(const pin::Model & model, const States & s)
{
  pin::Data d(model);
  double e_rnea = 0, e_aba = 0, e_minv = 0;
  for (size_t k = 0; k < std::min<size_t>(s.q.size(), 20); ++k)
  {
    pin::crba(model, d, CRef(s.q[k]));
    d.M.triangularView<Eigen::StrictlyLower>() =
      d.M.transpose().triangularView<Eigen::StrictlyLower>();
    const Eigen::MatrixXd M = d.M;
    const Eigen::VectorXd nle = pin::nonLinearEffects(model, d, CRef(s.q[k]), CRef(s.v[k]));
    const Eigen::VectorXd tau =
      pin::rnea(model, d, CRef(s.q[k]), CRef(s.v[k]), CRef(s.a[k]));
    e_rnea = std::max(e_rnea, (M * s.a[k] + nle - tau).norm() / (1.0 + tau.norm()));
    const Eigen::VectorXd a2 = pin::aba(model, d, CRef(s.q[k]), CRef(s.v[k]), CRef(tau));
    e_aba = std::max(e_aba, (a2 - s.a[k]).norm() / (1.0 + s.a[k].norm()));
    pin::computeMinverse(model, d, CRef(s.q[k]));
    d.Minv.triangularView<Eigen::StrictlyLower>() =
      d.Minv.transpose().triangularView<Eigen::StrictlyLower>();
    e_minv = std::max(e_minv,
                      (d.Minv * M - Eigen::MatrixXd::Identity(model.nv, model.nv)).norm());
  }
  std::printf("# check: rel|M a + nle - rnea| %.1e, rel|aba(rnea(a)) - a| %.1e, |Minv M - I| "
              "%.1e\n",
              e_rnea, e_aba, e_minv);
}

// pv's ddq and constraintDynamics' ddq on the same states (they solve the same equations).
static void check_pv(Work & w, const States & s)
{
  double e = 0;
  for (size_t k = 0; k < std::min<size_t>(s.q.size(), 20); ++k)
  {
    const Eigen::VectorXd a = pin::constraintDynamics(w.model, w.data_cd, s.q[k], s.v[k],
                                                      s.tau[k], w.cmodels, w.cdatas, w.prox);
    const Eigen::VectorXd b =
      pin::pv(w.model, w.data_pv, s.q[k], s.v[k], s.tau[k], w.pv_models, w.pv_datas, w.prox_pv);
    e = std::max(e, (a - b).norm() / (1.0 + a.norm()));
  }
  std::printf("# check: rel|ddq(pv) - ddq(constraintDynamics)| %.1e\n", e);
}

static void run_time(const Opts & o, std::vector<Case> & cases, const std::string & name, int dof)
{
  const double target = o.batch_ms * 1e-3;
  for (auto & c : cases)
  {
    long n = o.samples;
    double t = c.run(n);
    while (t < 0.02)
    {
      n *= 2;
      t = c.run(n);
    }
    c.n = std::max<long>(1, (long)(n * target / t));
  }
  for (int b = 0; b < o.batches; ++b)
    for (auto & c : cases)
      c.per.push_back(c.run(c.n) / (double)c.n * 1e9);
  for (auto & c : cases)
  {
    const auto mm = std::minmax_element(c.per.begin(), c.per.end());
    std::printf("%s %d %s %.1f\n", name.c_str(), dof, c.name.c_str(), median(c.per));
    std::printf("#   %s: min %.1f max %.1f ns, %ld calls/batch\n", c.name.c_str(), *mm.first,
                *mm.second, c.n);
  }
}

// --batch N: states/s of rnea, aba, crba over N states, loop and pool at each thread count.
static void run_batch(const Opts & o, const pin::Model & model, const std::string & name)
{
  const long N = o.batch;
  const States s = random_states(model, (int)N, o.seed);
  Eigen::MatrixXd Q(model.nq, N), V(model.nv, N), A(model.nv, N), T(model.nv, N);
  for (long i = 0; i < N; ++i)
  {
    Q.col(i) = s.q[i];
    V.col(i) = s.v[i];
    A.col(i) = s.a[i];
    T.col(i) = s.tau[i];
  }
  Eigen::MatrixXd out(model.nv, N);
  const int tmax = *std::max_element(o.threads.begin(), o.threads.end());
  pin::ModelPool pool(model, (size_t)tmax);
  pin::Data data(model);
  struct Variant
  {
    std::string label;
    std::function<void()> run;
    std::vector<double> rate;
  };
  std::vector<Variant> vs;
  if (selected(o, "rnea"))
  {
    vs.push_back({"rnea_batch_loop", [&] {
                    for (long i = 0; i < N; ++i)
                      out.col(i) = pin::rnea(model, data, Q.col(i), V.col(i), A.col(i));
                  }, {}});
    for (int t : o.threads)
      vs.push_back({"rnea_batch_pool_t" + std::to_string(t),
                    [&, t] { pin::rneaInParallel((size_t)t, pool, Q, V, A, out); }, {}});
  }
  if (selected(o, "aba"))
  {
    vs.push_back({"aba_batch_loop", [&] {
                    for (long i = 0; i < N; ++i)
                      out.col(i) = pin::aba(model, data, Q.col(i), V.col(i), T.col(i));
                  }, {}});
    for (int t : o.threads)
      vs.push_back({"aba_batch_pool_t" + std::to_string(t),
                    [&, t] { pin::abaInParallel((size_t)t, pool, Q, V, T, out); }, {}});
  }
  if (selected(o, "crba"))
  {
    // one nv x nv result per state would be N nv^2 doubles; keep the diagonal, as a
    // checksum that forces the work, so that memory traffic does not dominate
    vs.push_back({"crba_batch_loop", [&] {
                    for (long i = 0; i < N; ++i)
                      out.col(i) = pin::crba(model, data, Q.col(i)).diagonal();
                  }, {}});
    for (int t : o.threads)
      vs.push_back({"crba_batch_pool_t" + std::to_string(t), [&, t] {
                      pin::ModelPool::DataVector & datas = pool.getDatas();
                      const pin::ModelPool::ModelVector & models = pool.getModels();
                      omp_set_num_threads(t);
                      omp_set_dynamic(0);
                      long i = 0;
#pragma omp parallel for schedule(static)
                      for (i = 0; i < N; ++i)
                      {
                        const int id = omp_get_thread_num();
                        out.col(i) = pin::crba(models[(size_t)id], datas[(size_t)id], Q.col(i))
                                       .diagonal();
                      }
                    }, {}});
  }
  for (auto & v : vs)
    v.run(); // warm-up (and thread start-up)
  for (int r = 0; r < o.rounds; ++r)
    for (auto & v : vs)
    {
      const auto t0 = Clock::now();
      v.run();
      const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
      escape(out);
      v.rate.push_back((double)N / dt);
    }
  std::printf("# batch: %ld states, %d rounds, unit states/s (median over rounds)\n", N,
              o.rounds);
  for (auto & v : vs)
  {
    const auto mm = std::minmax_element(v.rate.begin(), v.rate.end());
    std::printf("%s %d %s %.0f\n", name.c_str(), model.nv, v.label.c_str(), median(v.rate));
    std::printf("#   %s: min %.0f max %.0f states/s\n", v.label.c_str(), *mm.first, *mm.second);
  }
}

int main(int argc, char ** argv)
{
  const Opts o = parse(argc, argv);
  if (o.mode == "info")
  {
    print_build_info();
    return 0;
  }
  if (o.urdf.empty())
    die("need --urdf PATH");
  pin::Model model;
  try
  {
    model = load_model(o);
  }
  catch (const std::exception & e)
  {
    die("cannot load " + o.urdf + ": " + e.what());
  }
  const std::string name = o.name.empty() ? model.name : o.name;
  pin::FrameIndex fid = (pin::FrameIndex)(model.nframes - 1);
  if (!o.frame.empty())
  {
    if (!model.existFrame(o.frame))
      die("--frame: no frame named " + o.frame);
    fid = model.getFrameId(o.frame);
  }
  if (o.mode != "calls")
  {
    print_build_info();
    std::printf("# model %s: urdf %s, root %s, nq %d, nv %d, njoints %d, nframes %d, frame '%s'\n",
                name.c_str(), o.urdf.c_str(), o.root.c_str(), model.nq, model.nv, model.njoints,
                model.nframes, model.frames[fid].name.c_str());
  }
  if (o.mode == "batch")
  {
    run_batch(o, model, name);
    return 0;
  }
  const States s = random_states(model, o.samples, o.seed);
  Work w(model, fid);
  std::vector<Case> cases = build_cases(o, w, s);
  if (o.mode == "calls")
  {
    cases.front().run(o.calls);
    escape(w);
    return 0;
  }
  checks(model, s);
  if (selected(o, "pv"))
    check_pv(w, s);
  run_time(o, cases, name, model.nv);
  std::fflush(stdout);
  return 0;
}
