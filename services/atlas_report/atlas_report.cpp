// The singularity atlas report behind `pkm atlas` (atlas_report.hpp): every analysis's atlas,
// written as JSON, CSV and PNG plots.

#include "atlas_report.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/plot/figure.hpp"

namespace pkm::atlas {

namespace {

using cli::branchJson;  // the JSON forms every pkm command writes
using cli::toJsonVector;

constexpr double kDeg = 180.0 / std::numbers::pi;

struct Analysis {
  std::string tag;    ///< "theta1_theta2"
  std::string label;  ///< "theta1,theta2"
  kin::Geometry g;
  sing::Atlas atlas;
};

std::string actuatedLabel(const kin::Geometry& g, const char* sep) {
  std::string s;
  for (int k = 0; k < g.num_actuated; ++k) {
    if (k > 0) s += sep;
    s += g.jointName(g.actuated[static_cast<std::size_t>(k)]);
  }
  return s;
}

nlohmann::json actuatedJson(const kin::Geometry& g) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k < g.num_actuated; ++k)
    a.push_back(g.jointName(g.actuated[static_cast<std::size_t>(k)]));
  return a;
}

std::string branchText(const kin::Branch& b) {
  std::string s;
  for (int i = 0; i < b.size; ++i) {
    if (i > 0) s += ",";
    s += b[i] > 0 ? "+1" : (b[i] < 0 ? "-1" : "0");
  }
  return s;
}

// The branch of a chart contains a point whose zero entries (singular chains) match anything.
bool onChart(const kin::Branch& point, const kin::Branch& chart) {
  for (int i = 0; i < chart.size; ++i) {
    if (point[i] != 0 && point[i] != chart[i]) return false;
  }
  return true;
}

nlohmann::json pointJson(const kin::Geometry& g, const sing::SpecialPoint& p) {
  const int n = g.num_chains;
  nlohmann::json components = nlohmann::json::array();
  for (const auto& a : p.classification.active)
    components.push_back(sing::componentName(a.component));
  nlohmann::json j = {{"type", sing::toString(p.classification.type)},
                      {"reason", p.classification.reason},
                      {"x", p.X.x()},
                      {"y", p.X.y()},
                      {"theta", toJsonVector(p.q.head(n))},
                      {"phi", toJsonVector(p.q.tail(n))},
                      {"branch", branchJson(p.branch)},
                      {"actuated", actuatedJson(g)},
                      {"corank", p.classification.corank},
                      {"components", components},
                      {"normal_ratio", p.normal_ratio},
                      {"found_by", p.source}};
  if (g.num_actuated == 2) j["fk_solutions"] = p.fk_solutions;
  return j;
}

void writeCurvesCsv(const Analysis& a, const std::filesystem::path& path) {
  std::ofstream out(path);
  const int n = a.g.num_chains;
  out << "curve,component,type,branch,x,y";
  for (int i = 0; i < n; ++i) out << ",theta" << i + 1;
  for (int i = 0; i < n; ++i) out << ",phi" << i + 1;
  out << ",h\n";
  char buf[64];
  for (std::size_t c = 0; c < a.atlas.curves.size(); ++c) {
    const auto& curve = a.atlas.curves[c];
    const std::string head = std::to_string(c) + "," + sing::componentName(curve.component) + "," +
                             sing::toString(curve.type) + ",\"" + branchText(curve.branch) + "\"";
    for (const auto& p : curve.points) {
      out << head;
      std::snprintf(buf, sizeof buf, ",%.9g,%.9g", p.X.x(), p.X.y());
      out << buf;
      for (int j = 0; j < 2 * n; ++j) {
        std::snprintf(buf, sizeof buf, ",%.9g", p.q(j));
        out << buf;
      }
      std::snprintf(buf, sizeof buf, ",%.6g\n", p.h);
      out << buf;
    }
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void writePointsCsv(const Analysis& a, const std::filesystem::path& path) {
  std::ofstream out(path);
  const int n = a.g.num_chains;
  out << "type,x,y";
  for (int i = 0; i < n; ++i) out << ",theta" << i + 1;
  for (int i = 0; i < n; ++i) out << ",phi" << i + 1;
  out << ",branch,corank,fk_solutions,reason\n";
  char buf[64];
  for (const auto& p : a.atlas.special_points) {
    out << sing::toString(p.classification.type);
    std::snprintf(buf, sizeof buf, ",%.10g,%.10g", p.X.x(), p.X.y());
    out << buf;
    for (int j = 0; j < 2 * n; ++j) {
      std::snprintf(buf, sizeof buf, ",%.12g", p.q(j));
      out << buf;
    }
    out << ",\"" << branchText(p.branch) << "\"," << p.classification.corank << ","
        << p.fk_solutions << ",\"" << p.classification.reason << "\"\n";
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void writeFkCsv(const sing::FkCountMap& fk, const std::string& a0, const std::string& a1,
                const std::filesystem::path& path) {
  std::ofstream out(path);
  out << a0 << "," << a1 << ",solutions\n";
  char buf[80];
  for (int j = 0; j < fk.grid.ny; ++j) {
    for (int i = 0; i < fk.grid.nx; ++i) {
      std::snprintf(buf, sizeof buf, "%.6f,%.6f,%d\n", fk.grid.x(i), fk.grid.y(j),
                    fk.counts[static_cast<std::size_t>(j * fk.grid.nx + i)]);
      out << buf;
    }
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void writeConditionCsv(const Analysis& a, const std::filesystem::path& path) {
  std::ofstream out(path);
  out << "branch,x,y,log10_cond_GT,normal_ratio\n";
  char buf[96];
  for (const auto& cm : a.atlas.condition_maps) {
    const std::string b = "\"" + branchText(cm.branch) + "\"";
    const auto& s = cm.log10_condition.grid;
    for (int j = 0; j < s.ny; ++j) {
      for (int i = 0; i < s.nx; ++i) {
        const double r = cm.normal_ratio.at(i, j);
        if (!std::isfinite(r)) continue;
        std::snprintf(buf, sizeof buf, ",%.6f,%.6f,%.6g,%.6g\n", s.x(i), s.y(j),
                      cm.log10_condition.at(i, j), r);
        out << b << buf;
      }
    }
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// ---- plots -----------------------------------------------------------------------------------

plot::GridValues gridValues(const sing::GridSpec& s, std::vector<double> values) {
  return {s.nx, s.ny, s.lo.x(), s.hi.x(), s.lo.y(), s.hi.y(), std::move(values)};
}

struct View {
  double x0, x1, y0, y1;
};

View workspaceView(const kin::Geometry& g, const sing::GridSpec& s) {
  View v{s.lo.x() - 0.15, s.hi.x() + 0.15, s.lo.y() - 0.15, s.hi.y() + 0.15};
  for (int i = 0; i < g.num_chains; ++i) {
    const auto& A = g.base[static_cast<std::size_t>(i)];
    v.x0 = std::fmin(v.x0, A.x() - 0.05);
    v.x1 = std::fmax(v.x1, A.x() + 0.05);
    v.y0 = std::fmin(v.y0, A.y() - 0.05);
    v.y1 = std::fmax(v.y1, A.y() + 0.05);
  }
  return v;
}

void drawBases(plot::Axes& ax, const kin::Geometry& g, bool labels) {
  std::vector<double> x, y;
  for (int i = 0; i < g.num_chains; ++i) {
    const auto& A = g.base[static_cast<std::size_t>(i)];
    x.push_back(A.x());
    y.push_back(A.y());
    if (labels) ax.text(A.x() + 0.01, A.y() + 0.01, "A" + std::to_string(i + 1), 11);
  }
  ax.markers(x, y, {plot::kBlack, plot::Marker::kSquare, 8, true, plot::kBlack, 1, ""});
}

// Colour index of the actuated chains' working modes of a curve (for the legend).
int modeIndex(const kin::Geometry& g, const kin::Branch& b) {
  int idx = 0;
  for (int i = 0; i < g.num_chains; ++i) {
    if (!sing::chainIsActuated(g, i)) continue;
    idx = 2 * idx + (b[i] < 0 ? 1 : 0);
  }
  return idx;
}

std::string modeLabel(const kin::Geometry& g, const kin::Branch& b) {
  std::string names, values;
  for (int i = 0; i < g.num_chains; ++i) {
    if (!sing::chainIsActuated(g, i)) continue;
    if (!names.empty()) {
      names += ",";
      values += ",";
    }
    names += "s" + std::to_string(i + 1);
    values += b[i] > 0 ? "+1" : "-1";
  }
  return names + "=" + values;
}

void drawSpecialPoints(plot::Axes& ax, const std::vector<sing::SpecialPoint>& pts,
                       const std::function<bool(const sing::SpecialPoint&, double&, double&)>& xy,
                       bool legend) {
  struct Kind {
    sing::SingularType type;
    plot::MarkerStyle style;
  };
  const Kind kinds[] = {
      {sing::SingularType::kPleat,
       {plot::kBlack, plot::Marker::kStar, 13, true, plot::kBlack, 1, "pleat"}},
      {sing::SingularType::kUmbrella,
       {plot::kRed, plot::Marker::kTriangle, 12, true, plot::kRed, 1, "umbrella (rank-1 point)"}},
      {sing::SingularType::kUnstable,
       {plot::kBlack, plot::Marker::kCross, 9, true, plot::kBlack, 1.5, "unstable point"}},
      {sing::SingularType::kFold,
       {plot::kBlack, plot::Marker::kCircle, 6, true, plot::kBlack, 1, "fold point"}},
  };
  for (const auto& k : kinds) {
    std::vector<double> x, y;
    for (const auto& p : pts) {
      double px = 0, py = 0;
      if (p.classification.type == k.type && xy(p, px, py)) {
        x.push_back(px);
        y.push_back(py);
      }
    }
    if (x.empty()) continue;
    plot::MarkerStyle s = k.style;
    if (!legend) s.label.clear();
    ax.markers(x, y, s);
  }
}

// Panel: the two-actuator singular loci in the workspace (the reference picture's first panel).
// One actuation singular curve (x, y its points in the panel's coordinates) in its working
// mode's colour, solid for a fold, dotted for an unstable curve; the legend names each mode's
// first fold and first unstable curve (`labelled` holds those already named).
void modeCurve(plot::Axes& ax, const kin::Geometry& g, const sing::SingularCurve& curve,
               const std::vector<double>& x, const std::vector<double>& y,
               std::set<std::pair<int, int>>& labelled, double fold_width, double unstable_width) {
  const int mode = modeIndex(g, curve.branch);
  const bool stable = curve.type == sing::SingularType::kFold;
  std::string label;
  if (labelled.insert({mode, stable ? 1 : 0}).second) {
    label = modeLabel(g, curve.branch) + (stable ? " fold" : " unstable");
  }
  ax.line(x, y,
          {plot::categorical(mode), stable ? fold_width : unstable_width,
           stable ? plot::Dash::kSolid : plot::Dash::kDotted, label});
}

void lociPanel(plot::Axes& ax, const Analysis& a) {
  const auto& g = a.g;
  const View v = workspaceView(g, a.atlas.grid);
  ax.xlim(v.x0, v.x1).ylim(v.y0, v.y1).equalAspect().xlabel("x [m]").ylabel("y [m]");
  ax.title(std::to_string(g.num_actuated) + " actuators (" + a.label +
           "): singular loci in the workspace\nsolid: stable (fold) branch, dotted: unstable "
           "(self-motion); dashed: passive chains stretched/folded");
  ax.heatMap(gridValues(a.atlas.grid, a.atlas.reachable),
             {0, 1, [](double) { return plot::kGrey; }, false, "", 1.0});
  // Passive chains' circles, whole (as in the reference picture).
  for (const auto& c : a.atlas.components) {
    if (c.kind != sing::ComponentKind::kChainFlex) continue;
    const auto k = static_cast<std::size_t>(c.chain);
    const double radii[2] = {g.l2[k] + g.l1[k], std::fabs(g.l2[k] - g.l1[k])};
    for (int r = 0; r < 2; ++r) {
      std::vector<double> x, y;
      for (int s = 0; s <= 360; ++s) {
        x.push_back(g.base[k].x() + radii[r] * std::cos(s * std::numbers::pi / 180));
        y.push_back(g.base[k].y() + radii[r] * std::sin(s * std::numbers::pi / 180));
      }
      ax.line(x, y,
              {plot::kBlack, r == 0 ? 1.3 : 1.0, plot::Dash::kDashed,
               "chain " + std::to_string(c.chain + 1) + (r == 0 ? " stretched" : " folded")});
    }
  }
  std::set<std::pair<int, int>> labelled;
  for (const auto& curve : a.atlas.curves) {
    if (curve.component.kind != sing::ComponentKind::kActuation) continue;
    std::vector<double> x, y;
    for (const auto& p : curve.points) {
      x.push_back(p.X.x());
      y.push_back(p.X.y());
    }
    modeCurve(ax, g, curve, x, y, labelled, 2.0, 1.8);
  }
  drawBases(ax, g, true);
  drawSpecialPoints(
      ax, a.atlas.special_points,
      [](const sing::SpecialPoint& p, double& x, double& y) {
        x = p.X.x();
        y = p.X.y();
        return true;
      },
      true);
  ax.legend(plot::Corner::kBottomLeft);
}

// Panel: log10 cond(G^T) over the workspace for one branch, rank-1 points marked.
void conditionPanel(plot::Axes& ax, const Analysis& a, const sing::ConditionMap& cm) {
  const View v = workspaceView(a.g, a.atlas.grid);
  int rank_one = 0;
  for (const auto& p : a.atlas.special_points) rank_one += onChart(p.branch, cm.branch) ? 1 : 0;
  char ratio[64];
  std::snprintf(ratio, sizeof ratio, "min sigma_min/sigma_max of N %.3g", cm.min_normal_ratio);
  ax.xlim(v.x0, v.x1).ylim(v.y0, v.y1).equalAspect().xlabel("x [m]").ylabel("y [m]");
  ax.title(std::to_string(a.g.num_actuated) + " actuators, branch (" + branchText(cm.branch) +
           "): " +
           (rank_one == 0 ? std::string("no rank loss")
                          : "contains " + std::to_string(rank_one) + " rank-1 point(s)") +
           "\n(" + ratio + "; red ^: G^T rank-1 points)");
  ax.heatMap(gridValues(cm.log10_condition.grid, cm.log10_condition.values),
             {0.0, 3.0, plot::viridis, true, "log10 cond(G^T)", 1.0});
  drawBases(ax, a.g, false);
  drawSpecialPoints(
      ax, a.atlas.special_points,
      [&](const sing::SpecialPoint& p, double& x, double& y) {
        x = p.X.x();
        y = p.X.y();
        return onChart(p.branch, cm.branch);
      },
      rank_one > 0);
  if (rank_one > 0) ax.legend(plot::Corner::kTopRight);
}

// Polyline of a curve projected to two joints, in degrees, broken where the angle wraps.
void projectedLine(const sing::SingularCurve& c, int jx, int jy, std::vector<double>& x,
                   std::vector<double>& y) {
  double px = 0, py = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const double ax = kin::wrapAngle(c.points[i].q(jx)) * kDeg;
    const double ay = kin::wrapAngle(c.points[i].q(jy)) * kDeg;
    if (i > 0 && (std::fabs(ax - px) > 180 || std::fabs(ay - py) > 180)) {
      x.push_back(NAN);
      y.push_back(NAN);
    }
    x.push_back(ax);
    y.push_back(ay);
    px = ax;
    py = ay;
  }
  x.push_back(NAN);
  y.push_back(NAN);
}

void projectionPanel(plot::Axes& ax, const Analysis& a, int jx, int jy, bool legend) {
  const auto& g = a.g;
  ax.xlim(-180, 180)
      .ylim(-180, 180)
      .xlabel(g.jointName(jx) + " [deg]")
      .ylabel(g.jointName(jy) + " [deg]");
  ax.title("singular curves projected to the (" + g.jointName(jx) + ", " + g.jointName(jy) +
           ") plane\n(" + a.label + " actuated)");
  std::set<std::pair<int, int>> labelled;
  bool passive_labelled = false;
  for (const auto& curve : a.atlas.curves) {
    std::vector<double> x, y;
    projectedLine(curve, jx, jy, x, y);
    if (curve.component.kind == sing::ComponentKind::kChainFlex) {
      ax.line(x, y,
              {plot::kBlack, 1.0, plot::Dash::kDashed,
               passive_labelled ? "" : "passive chains stretched/folded"});
      passive_labelled = true;
      continue;
    }
    modeCurve(ax, g, curve, x, y, labelled, 1.8, 1.5);
  }
  drawSpecialPoints(
      ax, a.atlas.special_points,
      [&](const sing::SpecialPoint& p, double& x, double& y) {
        x = kin::wrapAngle(p.q(jx)) * kDeg;
        y = kin::wrapAngle(p.q(jy)) * kDeg;
        return true;
      },
      legend);
  if (legend) ax.legend(plot::Corner::kBottomRight);
}

void fkPanel(plot::Axes& ax, const Analysis& a) {
  const auto& g = a.g;
  const auto& fk = *a.atlas.fk_counts;
  const int j0 = g.actuated[0];
  const int j1 = g.actuated[1];
  std::vector<double> values(fk.counts.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = fk.counts[i] > 0 ? fk.counts[i] : NAN;
  }
  plot::GridValues gv{fk.grid.nx,
                      fk.grid.ny,
                      fk.grid.lo.x() * kDeg,
                      fk.grid.hi.x() * kDeg,
                      fk.grid.lo.y() * kDeg,
                      fk.grid.hi.y() * kDeg,
                      values};
  ax.xlim(-180, 180)
      .ylim(-180, 180)
      .xlabel(g.jointName(j0) + " [deg]")
      .ylabel(g.jointName(j1) + " [deg]");
  ax.title("forward-kinematics solutions (kin::solveForward) across the (" + g.jointName(j0) +
           ", " + g.jointName(j1) + ") plane\nblank: none; black: singular curves' images");
  ax.heatMap(gv, {0.0, 4.0, plot::viridis, true, "number of FK solutions", 1.0});
  for (const auto& curve : a.atlas.curves) {
    std::vector<double> x, y;
    projectedLine(curve, j0, j1, x, y);
    const bool stable = curve.type == sing::SingularType::kFold;
    ax.line(x, y, {plot::kBlack, 1.0, stable ? plot::Dash::kSolid : plot::Dash::kDotted, ""});
  }
  drawSpecialPoints(
      ax, a.atlas.special_points,
      [&](const sing::SpecialPoint& p, double& x, double& y) {
        x = kin::wrapAngle(p.q(j0)) * kDeg;
        y = kin::wrapAngle(p.q(j1)) * kDeg;
        return true;
      },
      true);
  ax.legend(plot::Corner::kBottomLeft);
}

// The other branch to show beside the configured one: the most umbrellas, then most -1's.
const sing::ConditionMap* secondBranch(const Analysis& a) {
  const sing::ConditionMap* best = nullptr;
  std::pair<int, int> best_key{-1, -1};
  for (const auto& cm : a.atlas.condition_maps) {
    if (cm.branch == a.g.branch) continue;
    int count = 0;
    for (const auto& p : a.atlas.special_points) {
      count +=
          (p.classification.type == sing::SingularType::kUmbrella && onChart(p.branch, cm.branch));
    }
    int minus = 0;
    for (int i = 0; i < cm.branch.size; ++i) minus += cm.branch[i] < 0;
    if (std::pair<int, int>{count, minus} > best_key) {
      best_key = {count, minus};
      best = &cm;
    }
  }
  return best;
}

const sing::ConditionMap* configuredBranch(const Analysis& a) {
  for (const auto& cm : a.atlas.condition_maps) {
    if (cm.branch == a.g.branch) return &cm;
  }
  return a.atlas.condition_maps.empty() ? nullptr : &a.atlas.condition_maps.front();
}

std::vector<std::string> writePlots(const std::vector<Analysis>& analyses,
                                    const std::filesystem::path& dir) {
  std::vector<std::string> files;
  const auto save = [&](const plot::Figure& f, const std::string& name) {
    f.savePng((dir / name).string());
    files.push_back(name);
  };
  const Analysis* two = nullptr;
  const Analysis* many = nullptr;
  for (const auto& a : analyses) {
    if (a.g.num_actuated == 2) {
      if (two == nullptr) two = &a;
      plot::Figure loci(900, 860);
      lociPanel(loci.axes(), a);
      save(loci, a.tag + "_workspace.png");
      // Figs. 4-5: projections to (a1, a2), (a1, theta_p), (a1, phi_p) for the first
      // passive chain p (theta1, theta2 actuated: (theta1, theta2), (theta1, theta3),
      // (theta1, phi3)).
      const int j0 = a.g.actuated[0];
      std::vector<int> ys = {a.g.actuated[1]};
      for (int i = 0; i < a.g.num_chains && ys.size() < 3; ++i) {
        if (!sing::chainIsActuated(a.g, i)) {
          ys.push_back(a.g.theta(i));
          ys.push_back(a.g.phi(i));
        }
      }
      for (int j = 0; j < a.g.numJoints() && ys.size() < 3; ++j) {
        if (j != j0 && std::find(ys.begin(), ys.end(), j) == ys.end()) ys.push_back(j);
      }
      plot::Figure proj(1950, 680, 1, 3);
      for (int k = 0; k < 3; ++k)
        projectionPanel(proj.axes(0, k), a, j0, ys[static_cast<std::size_t>(k)], k == 0);
      save(proj, a.tag + "_projections.png");
      if (a.atlas.fk_counts) {
        plot::Figure fk(900, 820);
        fkPanel(fk.axes(), a);
        save(fk, a.tag + "_fk_count.png");
      }
    } else {
      // The overview shows the full actuation (the most actuators; the last of them).
      if (many == nullptr || a.g.num_actuated >= many->g.num_actuated) many = &a;
      const int count = static_cast<int>(a.atlas.condition_maps.size());
      const int cols = std::min(4, count);
      const int rows = (count + cols - 1) / cols;
      plot::Figure cond(620 * cols, 560 * rows, rows, cols);
      for (int k = 0; k < count; ++k) {
        conditionPanel(cond.axes(k / cols, k % cols), a,
                       a.atlas.condition_maps[static_cast<std::size_t>(k)]);
      }
      save(cond, a.tag + "_condition.png");
    }
  }
  // The overview, like shared/reference/hkust-rig-singularities.png.
  std::vector<std::function<void(plot::Axes&)>> panels;
  if (two != nullptr) panels.emplace_back([two](plot::Axes& ax) { lociPanel(ax, *two); });
  if (many != nullptr) {
    if (const auto* cm = configuredBranch(*many)) {
      panels.emplace_back([many, cm](plot::Axes& ax) { conditionPanel(ax, *many, *cm); });
    }
    if (const auto* cm = secondBranch(*many)) {
      panels.emplace_back([many, cm](plot::Axes& ax) { conditionPanel(ax, *many, *cm); });
    }
  }
  if (!panels.empty()) {
    plot::Figure overview(820 * static_cast<int>(panels.size()), 800, 1,
                          static_cast<int>(panels.size()));
    for (std::size_t k = 0; k < panels.size(); ++k)
      panels[k](overview.axes(0, static_cast<int>(k)));
    save(overview, "singularities.png");
  }
  return files;
}

nlohmann::json analysisJson(const Analysis& a, std::vector<std::string>& files,
                            const std::filesystem::path& dir) {
  const auto& atlas = a.atlas;
  nlohmann::json j;
  j["actuated"] = actuatedJson(a.g);
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& c : atlas.components) comps.push_back(sing::componentName(c));
  j["components"] = comps;
  nlohmann::json pts = nlohmann::json::array();
  std::map<std::string, int> by_type;
  for (const auto& p : atlas.special_points) {
    pts.push_back(pointJson(a.g, p));
    by_type[sing::toString(p.classification.type)]++;
  }
  j["special_points"] = pts;
  nlohmann::json curves = nlohmann::json::array();
  int stable = 0;
  int unstable = 0;
  for (std::size_t c = 0; c < atlas.curves.size(); ++c) {
    const auto& curve = atlas.curves[c];
    (curve.type == sing::SingularType::kFold ? stable : unstable)++;
    curves.push_back({{"id", c},
                      {"component", sing::componentName(curve.component)},
                      {"type", sing::toString(curve.type)},
                      {"branch", branchJson(curve.branch)},
                      {"closed", curve.closed},
                      {"points", curve.points.size()}});
  }
  j["curves"] = curves;
  nlohmann::json summary = {{"curves_stable", stable},
                            {"curves_unstable", unstable},
                            {"special_points_by_type", by_type}};
  nlohmann::json cond = nlohmann::json::array();
  for (const auto& cm : atlas.condition_maps) {
    double max_log = -1e300;
    for (double v : cm.log10_condition.values) {
      if (std::isfinite(v)) max_log = std::fmax(max_log, v);
    }
    int rank_one = 0;
    for (const auto& p : atlas.special_points) rank_one += onChart(p.branch, cm.branch) ? 1 : 0;
    cond.push_back({{"branch", branchJson(cm.branch)},
                    {"min_normal_ratio", cm.min_normal_ratio},
                    {"max_log10_condition", max_log},
                    {"special_points", rank_one}});
  }
  j["condition"] = cond;
  if (atlas.fk_counts) {
    std::map<std::string, int> histogram;
    for (int c : atlas.fk_counts->counts) histogram[c < 0 ? "self-motion" : std::to_string(c)]++;
    summary["fk_count_histogram"] = histogram;
  }
  j["summary"] = summary;
  j["grid"] = {{"nx", atlas.grid.nx},
               {"ny", atlas.grid.ny},
               {"x", {atlas.grid.lo.x(), atlas.grid.hi.x()}},
               {"y", {atlas.grid.lo.y(), atlas.grid.hi.y()}}};
  // CSV files.
  writeCurvesCsv(a, dir / (a.tag + "_curves.csv"));
  files.push_back(a.tag + "_curves.csv");
  writePointsCsv(a, dir / (a.tag + "_special_points.csv"));
  files.push_back(a.tag + "_special_points.csv");
  if (atlas.fk_counts) {
    writeFkCsv(*atlas.fk_counts, a.g.jointName(a.g.actuated[0]), a.g.jointName(a.g.actuated[1]),
               dir / (a.tag + "_fk_count.csv"));
    files.push_back(a.tag + "_fk_count.csv");
  }
  if (a.g.num_actuated > 2) {
    writeConditionCsv(a, dir / (a.tag + "_condition.csv"));
    files.push_back(a.tag + "_condition.csv");
  }
  return j;
}

}  // namespace

std::vector<kin::Geometry> defaultActuations(const kin::Geometry& base) {
  std::vector<kin::Geometry> actuations;
  // Every degraded mode with one drive lost (nu - 1 actuators), in the config's order with
  // the last actuator dropped first: theta1,theta2 (Example 2) leads for the rig.
  if (base.num_actuated > 2) {
    for (int lost = base.num_actuated - 1; lost >= 0; --lost) {
      std::vector<int> subset;
      for (int k = 0; k < base.num_actuated; ++k) {
        if (k != lost) subset.push_back(base.actuated[static_cast<std::size_t>(k)]);
      }
      actuations.push_back(base.withActuated(subset));
    }
  }
  actuations.push_back(base);
  return actuations;
}

Report writeReport(const ReportRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (r.actuations.empty()) throw std::invalid_argument("atlas report: no actuation to analyse");
  std::error_code ec;
  std::filesystem::create_directories(r.dir, ec);
  if (ec || !std::filesystem::is_directory(r.dir)) {
    throw std::runtime_error("cannot create output directory '" + r.dir.string() + "'" +
                             (ec ? ": " + ec.message() : ": not a directory"));
  }
  Report report;
  report.json_path = r.dir / "atlas.json";
  {
    std::ofstream probe(report.json_path);
    if (!probe) {
      throw std::runtime_error("cannot write to output directory '" + r.dir.string() + "'");
    }
  }
  auto progress = [&](double f, const std::string& stage) {
    if (r.progress) r.progress(f, stage);
  };
  std::vector<Analysis> analyses;
  for (std::size_t k = 0; k < r.actuations.size(); ++k) {
    Analysis a;
    a.g = r.actuations[k];
    a.tag = actuatedLabel(a.g, "_");
    a.label = actuatedLabel(a.g, ",");
    sing::AtlasOptions opt;
    opt.grid_points = r.grid;
    opt.branches = r.branches;
    const double share = 0.95 / static_cast<double>(r.actuations.size());
    opt.progress = [&, k, share, label = a.label](double f, const char* stage) {
      progress(static_cast<double>(k) * share + f * share, label + ": " + stage);
    };
    a.atlas = sing::buildAtlas(a.g, opt);
    analyses.push_back(std::move(a));
  }

  progress(0.95, "writing files and plots");
  nlohmann::json& out = report.json;
  out["config"] = r.config;
  out["actuated"] = actuatedJson(r.actuated_given ? r.actuations.front() : r.actuations.back());
  nlohmann::json all_points = nlohmann::json::array();
  nlohmann::json list = nlohmann::json::array();
  for (const auto& a : analyses) {
    nlohmann::json j = analysisJson(a, report.files, r.dir);
    for (const auto& p : j["special_points"]) all_points.push_back(p);
    list.push_back(std::move(j));
  }
  report.special_points = all_points.size();
  out["special_points"] = all_points;
  out["analyses"] = list;
  const std::vector<std::string> pngs = writePlots(analyses, r.dir);
  report.files.insert(report.files.end(), pngs.begin(), pngs.end());
  out["files"] = report.files;
  report.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
                     r.elapsed_before_s;
  out["elapsed_s"] = report.elapsed_s;
  {
    std::ofstream f(report.json_path);
    f << out.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + report.json_path.string());
  }
  progress(1.0, "done");
  return report;
}

}  // namespace pkm::atlas
