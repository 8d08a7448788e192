// pkm simulate: open-loop forward dynamics of the plant for given actuator torques.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "pkm/sim/plant.hpp"
#include "pkm/sim/plant_interface.hpp"

namespace pkm::cli {

void declareSimulate(CLI::App& c) {
  cmdline::setProse(
      c,
      "Open-loop forward dynamics of the constrained mechanism (paper eq. 7-13) with the drives\n"
      "of the config (torque limits, friction, rotor inertia), from the end-effector state\n"
      "X,Y [m], VX,VY [m/s] on the config's working mode.\n");
  declareConfig(c);
  cmdline::value(c, "initial", "X,Y,VX,VY", "the end-effector state at t = 0")->required();
  cmdline::value(c, "torques", "CSV",
                 "rows t,tau1,..,tau_nu [s, N m], t increasing; each row holds until the next "
                 "(zero-order hold), zero torque before the first row; an optional header line "
                 "and lines starting with # are skipped")
      ->required();
  cmdline::value(c, "dt", "DT",
                 "control period [s]: the torque is sampled and a row written "
                 "every DT")
      ->required();
  cmdline::value(c, "out", "CSV",
                 "t,x,y,vx,vy,theta1..thetaN,phi1..phiN,kinetic_energy ('-': stdout)")
      ->required();
  cmdline::value(c, "duration", "T", "simulated time [s]")->default_str("the last row's t");
  cmdline::value(c, "substeps", "K", "RK4 steps per period")->default_str("4");
  cmdline::value(c, "integrator", "ambient|reduced",
                 "ambient: RK4 on Theta with projection onto the manifold; reduced: RK4 on X "
                 "(stops near a chain singularity)")
      ->default_str("ambient");
  cmdline::flag(c, "no-friction", "drop the drives' viscous and Coulomb friction");
  cmdline::value(c, "plant", "model|mujoco",
                 "model: the project's model of the mechanism; mujoco: MuJoCo built from the "
                 "same config (RK4, 0.1 ms steps, the loops closed by soft equality "
                 "constraints; --substeps and --integrator do not apply)")
      ->default_str("model");
}

namespace {

struct TorqueRow {
  double t;
  std::vector<double> tau;
};

bool isNumber(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<TorqueRow> readTorques(const std::string& path, int nu) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the torque file");
  std::vector<TorqueRow> rows;
  std::string line;
  int line_no = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++line_no;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields = splitComma(line);
    for (auto& f : fields) f = trim(f);
    if (first && !isNumber(fields[0])) {  // header
      first = false;
      continue;
    }
    first = false;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (static_cast<int>(fields.size()) != nu + 1) {
      throw std::runtime_error(where + "expected " + std::to_string(nu + 1) +
                               " columns (t and one torque per actuator), got " +
                               std::to_string(fields.size()));
    }
    TorqueRow row{};
    try {
      row.t = parseNumber(fields[0], "t");
      for (int k = 1; k <= nu; ++k) {
        row.tau.push_back(
            parseNumber(fields[static_cast<std::size_t>(k)], "tau" + std::to_string(k)));
      }
    } catch (const UsageError& e) {
      throw std::runtime_error(where + e.what());
    }
    if (!rows.empty() && !(row.t > rows.back().t)) {
      throw std::runtime_error(where + "t must increase from row to row");
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw std::runtime_error(path + ": no torque rows");
  return rows;
}

void writeRow(std::FILE* out, const sim::PlantState& s) {
  std::fprintf(out, "%.15g,%.15g,%.15g,%.15g,%.15g", s.t, s.X.x(), s.X.y(), s.X_d.x(), s.X_d.y());
  for (int j = 0; j < s.q.size(); ++j) std::fprintf(out, ",%.15g", s.q(j));
  std::fprintf(out, ",%.15g\n", s.kinetic_energy);
}

}  // namespace

int runSimulate(const Args& args) {
  const model::Mechanism m = loadConfig(args);
  const std::vector<double> initial = args.numbers("initial");
  if (initial.size() != 4) throw UsageError("--initial: expected x,y,vx,vy");
  const double dt = args.number("dt");
  if (!(dt > 0.0)) throw UsageError("--dt must be positive");
  sim::PlantOptions options;
  options.period = dt;
  const double substeps = args.number("substeps", options.substeps);
  if (!(substeps >= 1.0) || substeps != std::floor(substeps) || substeps > 1e6) {
    throw UsageError("--substeps must be a whole number >= 1");
  }
  options.substeps = static_cast<int>(substeps);
  options.friction = !args.has("no-friction");
  const std::string integrator = args.get("integrator", "ambient");
  if (integrator == "ambient") {
    options.integrator = sim::Integrator::kAmbientProjected;
  } else if (integrator == "reduced") {
    options.integrator = sim::Integrator::kReduced;
  } else {
    throw UsageError("--integrator must be 'ambient' or 'reduced'");
  }
  sim::PlantKind kind = sim::PlantKind::kModel;
  try {
    kind = sim::parsePlantKind(args.get("plant", "model"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--plant: ") + e.what());
  }
  const std::string out_path = args.get("out");

  std::unique_ptr<sim::PlantInterface> plant_ptr;
  try {
    plant_ptr = sim::makePlant(kind, m, options);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("plant: ") + e.what());
  }
  sim::PlantInterface& plant = *plant_ptr;
  const int nu = plant.geometry().num_actuated;
  const std::vector<TorqueRow> rows = readTorques(args.get("torques"), nu);
  const double duration = args.number("duration", rows.back().t);
  if (!(duration >= 0.0)) throw UsageError("--duration must be non-negative");
  const auto steps = static_cast<long>(std::llround(duration / dt));

  const Eigen::Vector2d X0(initial[0], initial[1]), V0(initial[2], initial[3]);
  const kin::Status rs = plant.reset(X0, V0);
  if (rs != kin::Status::kOk) {
    throw std::runtime_error("initial state (" + std::to_string(X0.x()) + ", " +
                             std::to_string(X0.y()) + ") on branch " +
                             kin::formatBranch(plant.geometry().branch) + ": " + kin::toString(rs));
  }

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(nullptr, &std::fclose);
  std::FILE* out = stdout;
  if (out_path != "-") {
    file.reset(std::fopen(out_path.c_str(), "w"));
    if (!file) throw std::runtime_error(out_path + ": cannot open for writing");
    out = file.get();
  }
  std::fprintf(out, "t,x,y,vx,vy");
  for (int j = 0; j < plant.geometry().numJoints(); ++j) {
    std::fprintf(out, ",%s", plant.geometry().jointName(j).c_str());
  }
  std::fprintf(out, ",kinetic_energy\n");
  writeRow(out, plant.state());

  kin::ActuatorVector tau = kin::ActuatorVector::Zero(nu);
  std::size_t next = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    while (next < rows.size() && rows[next].t <= t + 1e-9 * dt) {  // zero-order hold
      for (int j = 0; j < nu; ++j) tau(j) = rows[next].tau[static_cast<std::size_t>(j)];
      ++next;
    }
    const kin::Status s = plant.step(tau);
    if (s != kin::Status::kOk) {
      std::fflush(out);
      throw std::runtime_error("simulation stopped at t = " + std::to_string(t) +
                               " s: " + kin::toString(s));
    }
    writeRow(out, plant.state());
  }
  return 0;
}

}  // namespace pkm::cli
