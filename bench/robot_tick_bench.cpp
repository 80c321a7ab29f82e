// bench/robot_tick_bench.cpp: latency of one controller tick and cost of one closed-loop simulation
// step on a URDF robot (UrdfModel: Pinocchio's CRBA, RNEA, Cholesky). Built by bench/run.py through
// bench/CMakeLists.txt (Pinocchio from the venv's cmeel.prefix) and run once per robot; prints one
// JSON object.
//
// The run is the one gpiftc.simulate() makes of the same Scenario: bench/run.py writes the fields
// of Scenario.to_spec() that the benchmark's scenarios set (--spec FILE, one "key values..." line
// each) and the sampled reference (q_d, q̇_d, q̈_d, steps × n each, row-major doubles), and this
// program builds the blocks with gpiftc::dispatch, as run_simulation does.
//
// Tick = FtcController::step around PD+ and around computed torque, each with the nominal model on
// the plant's RK4 (the default: rows pd_plus, computed_torque) and on semi-implicit Euler
// (nominal_integrator = semi_implicit_euler: rows pd_plus_nominal_sie, computed_torque_nominal_sie),
// in the same run. model_calls_ns: the p50 of each
// of the model's dynamics calls at the PD+ run's states, where a tick's time goes. The true plant (FaultyPlant:
// RK4, friction, the disturbance and the actuator fault) runs in the same loop outside the timed
// region. --trajectory FILE writes the true q of the first timed repetition around PD+ (steps × n),
// so that bench/run.py can check it against gpiftc.simulate().
//
//   robot_tick_bench --spec FILE [--quick] [--reps R] [--trajectory FILE]
#include <gpiftc/dispatch.hpp>
#include <pinocchio/algorithm/aba.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_timing.hpp"

namespace {

using namespace bench_timing;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "robot_tick_bench: %s\n", what.c_str());
  std::exit(2);
}

/// The spec file: key → its whitespace-separated values.
using Spec = std::map<std::string, std::vector<std::string>>;

Spec read_spec(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("--spec: cannot read " + path);
  Spec s;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string key, w;
    if (!(words >> key)) continue;
    auto& v = s[key];
    while (words >> w) v.push_back(w);
  }
  return s;
}

const std::vector<std::string>& words(const Spec& s, const std::string& key) {
  const auto it = s.find(key);
  if (it == s.end()) fail("--spec: no line '" + key + "'");
  return it->second;
}
gpiftc::Values numbers(const Spec& s, const std::string& key) {
  gpiftc::Values out;
  for (const auto& w : words(s, key)) out.push_back(std::strtod(w.c_str(), nullptr));
  return out;
}
double number(const Spec& s, const std::string& key) {
  const auto v = numbers(s, key);
  if (v.size() != 1) fail("--spec: '" + key + "' must have one value");
  return v[0];
}

/// The RunConfig of the spec around the inner controller `kind`, its nominal model on `nominal`.
gpiftc::RunConfig run_config(const Spec& s, gpiftc::NominalKind kind, gpiftc::NominalIntegrator nominal) {
  gpiftc::RunConfig c;
  auto& n = c.nominal;
  n.model.kind = gpiftc::PlantKind::urdf;
  auto& u = n.model.urdf;
  u.path = words(s, "urdf.path").at(0);
  u.joints = words(s, "urdf.joints");
  u.locked_joints = words(s, "urdf.locked_joints");
  u.locked_values = numbers(s, "urdf.locked_values");
  u.gravity = numbers(s, "urdf.gravity");
  n.model.parameters = numbers(s, "nominal.model.parameters");
  n.controller.kind = kind;
  n.controller.pd_plus.kp = numbers(s, "pd_plus.kp");
  n.controller.pd_plus.kv = numbers(s, "pd_plus.kv");
  n.controller.computed_torque.kp = numbers(s, "computed_torque.kp");
  n.controller.computed_torque.kv = numbers(s, "computed_torque.kv");
  n.nominal_integrator = nominal;
  n.tau_max = numbers(s, "nominal.tau_max");
  n.dt = number(s, "nominal.dt");
  n.steps = (long long)number(s, "nominal.steps");
  n.q0 = numbers(s, "nominal.q0");
  n.dq0 = numbers(s, "nominal.dq0");
  c.ftc.zeta = numbers(s, "ftc.zeta");
  c.ftc.omega_n = numbers(s, "ftc.omega_n");
  c.ftc.threshold = numbers(s, "ftc.threshold");
  c.plant.parameters = numbers(s, "plant.parameters");
  auto& f = c.plant.actuator_fault;
  f.shape = gpiftc::FaultShape(int(number(s, "plant.actuator_fault.shape")));
  f.magnitude = numbers(s, "plant.actuator_fault.magnitude");
  f.onset = number(s, "plant.actuator_fault.onset");
  auto& d = c.plant.disturbance;
  d.offset = numbers(s, "plant.disturbance.offset");
  d.amplitude = numbers(s, "plant.disturbance.amplitude");
  d.frequency = number(s, "plant.disturbance.frequency");
  d.phase = number(s, "plant.disturbance.phase");
  c.monitor.error_limit_deg = number(s, "monitor.error_limit_deg");
  c.monitor.torque_limit = numbers(s, "monitor.torque_limit");
  c.record.decimation = 0;
  return c;
}

/// The reference file: q_d, then q̇_d, then q̈_d, steps × n doubles each.
struct RefData {
  std::vector<double> q, dq, ddq;
  long long rows = 0;
  gpiftc::ReferenceTable table() const { return {q.data(), dq.data(), ddq.data(), rows}; }
};

RefData read_reference(const std::string& path, long long steps, int n) {
  RefData r;
  r.rows = steps;
  const size_t count = size_t(steps) * size_t(n);
  r.q.resize(count);
  r.dq.resize(count);
  r.ddq.resize(count);
  std::ifstream in(path, std::ios::binary);
  for (auto* v : {&r.q, &r.dq, &r.ddq})
    if (!in.read(reinterpret_cast<char*>(v->data()), std::streamsize(count * sizeof(double))))
      fail("reference: " + path + " has fewer than 3 × " + std::to_string(count) + " doubles");
  return r;
}

struct Result {
  Stats tick;
  double batch_mean_ns = 0;  // timer-free mean over a replay of the recorded measurements
  double max_error_deg = 0;  // of the timed closed loop
  double sim_ns_per_step = 0, sim_wall_s = 0;
  double sim_max_error_deg = 0;
  bool tolerant = false;
  std::string model_calls_ns;  // model_calls() at this run's states
};

/// p50 [ns] of each of the model's dynamics calls (Pinocchio's algorithms behind UrdfModel) at the
/// states of the first timed repetition: where a tick's time goes; and, for comparison, Pinocchio's
/// computeCoriolisMatrix times a vector, which coriolis() and feedforward() do without, and its
/// aba, which forward_dynamics() replaces.
template <class Model, class V>
std::string model_calls(const Model& model, const std::vector<V>& q, const std::vector<V>& dq, double per_ns) {
  const size_t count = std::min<size_t>(q.size(), 20000);
  auto time = [&](const char* name, auto call) {
    std::vector<unsigned> cycles;
    cycles.reserve(count);
    for (size_t k = 0; k < count; ++k) {
      V a = q[k], b = dq[k];
      const unsigned long long t0 = stamp_begin();
      clobber(a);
      clobber(b);
      use(call(a, b));
      cycles.push_back(unsigned(stamp_end() - t0));
    }
    char line[96];
    std::snprintf(line, sizeof line, "\"%s\": %.1f", name, stats_of(cycles, per_ns).p50);
    return std::string(line);
  };
  pinocchio::Data data(model.pinocchio_model());
  Eigen::VectorXd q_pinocchio = pinocchio::neutral(model.pinocchio_model()), v_pinocchio;
  const auto coriolis_matrix_times = [&](const V& a, const V& b) {  // the C(q, q̇) v it replaces
    gpiftc::to_pinocchio_configuration(model.robot(), a, q_pinocchio);
    v_pinocchio = b;
    pinocchio::computeCoriolisMatrix(model.pinocchio_model(), data, q_pinocchio, v_pinocchio);
    return V(data.C * b);
  };
  Eigen::VectorXd tau_pinocchio;
  const auto aba = [&](const V& a, const V& b) {  // the forward dynamics it replaces
    gpiftc::to_pinocchio_configuration(model.robot(), a, q_pinocchio);
    v_pinocchio = b;
    tau_pinocchio = b;
    return V(pinocchio::aba(model.pinocchio_model(), data, gpiftc::PinocchioVector(q_pinocchio),
                            gpiftc::PinocchioVector(v_pinocchio), gpiftc::PinocchioVector(tau_pinocchio)));
  };
  return "{" + time("inertia (crba)", [&](const V& a, const V&) { return model.inertia(a); }) + ", " +
         time("coriolis (bilinear RNEA)", [&](const V& a, const V& b) { return model.coriolis(a, b, b); }) + ", " +
         time("feedforward (bilinear RNEA: H a + C v + g)",
              [&](const V& a, const V& b) { return model.feedforward(a, b, b, b); }) +
         ", " + time("gravity (computeGeneralizedGravity)", [&](const V& a, const V&) { return model.gravity(a); }) +
         ", " + time("bias (nonLinearEffects)", [&](const V& a, const V& b) { return model.bias(a, b); }) + ", " +
         time("forward_dynamics (crba, bias RNEA, sparse Cholesky)",
              [&](const V& a, const V& b) { return model.forward_dynamics(a, b, b); }) +
         ", " + time("computeCoriolisMatrix, times a vector (not called)", coriolis_matrix_times) + ", " +
         time("aba (not called)", aba) + "}";
}

/// reps × steps timed ticks in closed loop with the true plant, a timer-free replay, then
/// sim_reps runs of simulate() without a trace.
template <class Blocks, class Inner>
Result bench(const gpiftc::RunConfig& c, const Blocks& b, const Inner& inner, const RefData& ref, int reps,
             int sim_reps, double per_ns, std::vector<double>* trajectory) {
  using Model = typename Blocks::model_type;
  constexpr int N = Model::dof;
  using V = gpiftc::Vec<double, N>;
  auto ctl = gpiftc::make_controller(c, b, inner);
  const auto& sc = b.scenario;
  const long long K = sc.steps;
  const int n = b.n;
  const auto table = ref.table();
  std::vector<unsigned> cycles;
  cycles.reserve(size_t(K) * size_t(reps));
  std::vector<V> rec_q(static_cast<size_t>(K)), rec_dq(static_cast<size_t>(K));
  Result res;
  for (int rep = 0; rep < reps; ++rep) {
    gpiftc::FaultyPlant<Model> plant(b.true_plant, gpiftc::detail::plant_faults(sc), sc.dt, sc.integrator);
    ctl.reset(sc.q0, sc.dq0);
    plant.reset(sc.q0, sc.dq0);
    for (long long k = 0; k < K; ++k) {
      const double t = double(k) * sc.dt;
      gpiftc::Reference<double, N> r{gpiftc::detail::row<double, N>(table.q, k, n),
                                     gpiftc::detail::row<double, N>(table.dq, k, n),
                                     gpiftc::detail::row<double, N>(table.ddq, k, n)};
      const auto& measured = plant.measure(t);
      V q = measured.q, dq = measured.dq;
      if (rep == 0) {
        rec_q[size_t(k)] = q;
        rec_dq[size_t(k)] = dq;
        if (trajectory)
          for (int i = 0; i < n; ++i) trajectory->push_back(plant.state().q(i));
        res.max_error_deg =
            std::max(res.max_error_deg, (plant.state().q - r.q).cwiseAbs().maxCoeff() * 180.0 / 3.14159265358979323846);
      }
      const unsigned long long t0 = stamp_begin();
      clobber(q);
      clobber(dq);
      clobber(r);
      const auto& u = ctl.step(q, dq, r);
      use(u);
      const unsigned long long t1 = stamp_end();
      cycles.push_back(unsigned(t1 - t0));
      plant.advance(t, u.tau_applied);
    }
  }
  res.tick = stats_of(cycles, per_ns);
  res.model_calls_ns = model_calls(b.true_plant, rec_q, rec_dq, per_ns);
  std::vector<double> means;
  for (int rep = 0; rep < std::max(3, reps); ++rep) {
    ctl.reset(sc.q0, sc.dq0);
    double sink = 0;
    const auto t0 = Clock::now();
    for (long long k = 0; k < K; ++k) {
      const gpiftc::Reference<double, N> r{gpiftc::detail::row<double, N>(table.q, k, n),
                                           gpiftc::detail::row<double, N>(table.dq, k, n),
                                           gpiftc::detail::row<double, N>(table.ddq, k, n)};
      sink += ctl.step(rec_q[size_t(k)], rec_dq[size_t(k)], r).tau_applied(0);
    }
    const auto t1 = Clock::now();
    use(sink);
    means.push_back(double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()) / double(K));
  }
  std::sort(means.begin(), means.end());
  res.batch_mean_ns = means[means.size() / 2];
  std::vector<double> walls;
  for (int rep = 0; rep < sim_reps; ++rep) {
    const auto t0 = Clock::now();
    const gpiftc::Summary sum = gpiftc::simulate(ctl, b.true_plant, sc, table);
    walls.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    res.sim_max_error_deg = sum.max_error_deg;
    res.tolerant = sum.tolerant;
  }
  std::sort(walls.begin(), walls.end());
  res.sim_wall_s = walls[walls.size() / 2];
  res.sim_ns_per_step = res.sim_wall_s * 1e9 / double(K);
  return res;
}

std::string out(const char* name, const Result& r) {
  char b[512];
  std::snprintf(b, sizeof b,
                ", \"batch_mean_ns\": %.1f, \"closed_loop_max_error_deg\": %.5f, \"sim_ns_per_step\": %.1f, "
                "\"sim_wall_s\": %.5f, \"sim_max_error_deg\": %.5f, \"tolerant\": %s}",
                r.batch_mean_ns, r.max_error_deg, r.sim_ns_per_step, r.sim_wall_s, r.sim_max_error_deg,
                r.tolerant ? "true" : "false");
  return std::string("    \"") + name + "\": " + json_stats(r.tick) + b;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int reps = 0;
  std::string spec_path, trajectory_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--spec") && i + 1 < argc)
      spec_path = argv[++i];
    else if (!std::strcmp(argv[i], "--trajectory") && i + 1 < argc)
      trajectory_path = argv[++i];
    else
      fail(std::string("unknown argument '") + argv[i] +
           "' (robot_tick_bench --spec FILE [--quick] [--reps R] "
           "[--trajectory FILE])");
  }
  if (spec_path.empty()) fail("--spec FILE is required");
  if (reps <= 0) reps = quick ? 2 : 10;
  const int sim_reps = quick ? 3 : 7;
  const Spec spec = read_spec(spec_path);
  const int cpu = pin_to_last_cpu();
  const double per_ns = calibrate();

  std::vector<std::string> rows;
  std::string calls;
  std::vector<double> trajectory;
  long long steps = 0;
  int dof = 0;
  try {
    using NI = gpiftc::NominalIntegrator;
    for (const auto nominal : {NI::same_as_plant, NI::semi_implicit_euler})
      for (const auto kind : {gpiftc::NominalKind::pd_plus, gpiftc::NominalKind::computed_torque}) {
        const gpiftc::RunConfig c = run_config(spec, kind, nominal);
        const bool pd = kind == gpiftc::NominalKind::pd_plus, first = pd && nominal == NI::same_as_plant;
        gpiftc::dispatch(c, [&](const auto& blocks, const auto& inner) {
          steps = blocks.scenario.steps;
          dof = blocks.n;
          const RefData ref = read_reference(words(spec, "reference").at(0), steps, dof);
          const Result r = bench(c, blocks, inner, ref, reps, sim_reps, per_ns,
                                 first && !trajectory_path.empty() ? &trajectory : nullptr);
          const std::string name =
              std::string(pd ? "pd_plus" : "computed_torque") + (nominal == NI::same_as_plant ? "" : "_nominal_sie");
          rows.push_back(out(name.c_str(), r));
          if (first) calls = r.model_calls_ns;
          return 0;
        });
      }
  } catch (const std::exception& e) {
    fail(e.what());
  }
  if (!trajectory_path.empty()) {
    std::ofstream t(trajectory_path, std::ios::binary);
    t.write(reinterpret_cast<const char*>(trajectory.data()), std::streamsize(trajectory.size() * sizeof(double)));
  }
  const Stats timer = bench_timer(steps * reps / 2, per_ns);
  std::printf(
      "{\n  \"timer\": \"%s\", \"stamps_per_ns\": %.6f, \"cpu\": %d, \"reps\": %d, \"steps\": %lld, \"dof\": %d,\n",
      BENCH_TSC ? "tsc (lfence; rdtsc .. rdtscp; lfence)" : "steady_clock", per_ns, cpu, reps, steps, dof);
  std::printf("  \"timer_overhead_ns\": %s},\n", json_stats(timer).c_str());
  std::printf("  \"model_calls_ns\": %s,\n", calls.c_str());
  std::string joined;
  for (size_t i = 0; i < rows.size(); ++i) joined += rows[i] + (i + 1 < rows.size() ? ",\n" : "\n");
  std::printf("  \"tick_ns\": {\n%s  }\n}\n", joined.c_str());
  return 0;
}
