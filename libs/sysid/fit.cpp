#include "sysid/fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "core/format.h"

namespace rdip::sysid {

namespace {

struct Segment {
  const Dataset* d;
  std::size_t begin, end;  // sample indices [begin, end)
  std::size_t step;        // residual every `step` samples
  std::size_t residuals() const { return 2 * ((end - begin - 1) / step); }
};

std::vector<Segment> make_segments(const std::vector<Dataset>& data, double segment, double residual_step) {
  std::vector<Segment> out;
  for (const auto& d : data) {
    const auto len = std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(segment / d.dt)));
    const auto step = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(residual_step / d.dt)));
    // Leave out the filter's edge transient at both ends.
    const auto margin = std::min<std::size_t>(d.size() / 4, static_cast<std::size_t>(std::lround(0.1 / d.dt)));
    for (std::size_t b = margin; b + len + margin <= d.size(); b += len) out.push_back({&d, b, b + len, step});
  }
  return out;
}

// Simulates one segment from its measured start state under the measured arm acceleration and
// writes the (alpha, beta) errors at every step-th sample after the start. False if non-finite.
bool segment_residuals(const model::Coefficients& h, const Segment& s, double* r) {
  const Dataset& d = *s.d;
  model::State x = d.state(s.begin);
  std::size_t out = 0;
  for (std::size_t k = s.begin; k + 1 < s.end; ++k) {
    const double u = 0.5 * (d.u(k) + d.u(k + 1));
    x = model::rk4_step(h, x, u, d.dt);
    if ((k + 1 - s.begin) % s.step == 0) {
      r[out++] = x.alpha - d.alpha.x[k + 1];
      r[out++] = x.beta - d.beta.x[k + 1];
    }
  }
  return std::isfinite(x.alpha) && std::isfinite(x.beta) && std::isfinite(x.dalpha) && std::isfinite(x.dbeta);
}

struct Free {
  double model::Params::*member;
  double scale;  // the fit sees value / scale
  double lower, upper;
};

model::Params with(const model::Params& base, const std::vector<Free>& free, const double* q) {
  model::Params p = base;
  for (std::size_t i = 0; i < free.size(); ++i) p.*free[i].member = q[i] * free[i].scale;
  return p;
}

class SegmentCost {
 public:
  SegmentCost(const Segment& s, const model::Params& base, const std::vector<Free>& free)
      : s_(s), base_(base), free_(free) {}
  bool operator()(double const* const* q, double* residuals) const {
    const model::Params p = with(base_, free_, q[0]);
    return segment_residuals(model::coefficients(p), s_, residuals);
  }

 private:
  Segment s_;
  const model::Params& base_;
  const std::vector<Free>& free_;
};

}  // namespace

std::vector<FreeParameter> table1_free_parameters() {
  std::vector<FreeParameter> f;
  for (const char* n : {"Ixx1", "Iyy1", "Izz1", "Ixz1", "Ixx2", "Iyy2", "Izz2", "Ixz2"}) f.push_back({n, 0.0, 1e-2});
  f.push_back({"c1", 3e-7, 1e-4});
  f.push_back({"c2", 3e-7, 1e-4});
  return f;
}

const std::vector<std::string>& length_names() {
  static const std::vector<std::string> names{"l1", "l2", "L1", "R1", "r1", "r2"};
  return names;
}

std::vector<FreeParameter> length_parameters(const model::Params& start, double bound) {
  std::vector<FreeParameter> f;
  for (const auto& n : length_names()) {
    const double v = start.*(model::find_field(n)->member);
    f.push_back({n, v * (1 - bound), v * (1 + bound)});
  }
  return f;
}

std::vector<std::string> FitOptions::validate(const model::Params&) const {
  std::vector<std::string> p;
  if (free.empty()) p.push_back("fit: no free parameters");
  for (std::size_t i = 0; i < free.size(); ++i) {
    const auto* f = model::find_field(free[i].name);
    if (!f) p.push_back("fit: unknown parameter '" + free[i].name + "'");
    if (!(free[i].lower <= free[i].upper))
      p.push_back("fit: bounds of " + free[i].name + ": lower " + format_number(free[i].lower) + " > upper " +
                  format_number(free[i].upper));
    for (std::size_t j = 0; j < i; ++j)
      if (free[j].name == free[i].name) p.push_back("fit: " + free[i].name + " is listed twice");
  }
  if (!(segment > 0.02)) p.push_back("fit: segment must be > 0.02 s, got " + format_number(segment));
  if (!(residual_step > 0 && residual_step <= segment / 2))
    p.push_back("fit: residual step must be in (0, segment/2], got " + format_number(residual_step));
  if (max_iterations < 0) p.push_back("fit: max iterations must be >= 0");
  return p;
}

TrajectoryError trajectory_error(const std::vector<Dataset>& data, const model::Params& p, double segment,
                                 double residual_step) {
  TrajectoryError e;
  const auto h = model::coefficients(p);
  double sa = 0, sb = 0;
  for (const Segment& s : make_segments(data, segment, residual_step)) {
    std::vector<double> r(s.residuals());
    if (!segment_residuals(h, s, r.data())) {
      e.rms_alpha = e.rms_beta = e.max_alpha = e.max_beta = INFINITY;
      return e;
    }
    for (std::size_t i = 0; i < r.size(); i += 2) {
      sa += r[i] * r[i], sb += r[i + 1] * r[i + 1];
      e.max_alpha = std::max(e.max_alpha, std::abs(r[i]));
      e.max_beta = std::max(e.max_beta, std::abs(r[i + 1]));
    }
    e.residuals += r.size();
  }
  if (e.residuals) e.rms_alpha = std::sqrt(2 * sa / e.residuals), e.rms_beta = std::sqrt(2 * sb / e.residuals);
  return e;
}

Result<FitResult> fit_trajectories(const std::vector<Dataset>& data, const model::Params& start_in, const FitOptions& o) {
  if (auto p = o.validate(start_in); !p.empty()) return Error{join_problems(p)};
  if (data.empty()) return Error{"fit: no recordings"};
  FitResult out;
  out.start = start_in;
  std::vector<Free> free;
  for (const auto& f : o.free) {
    double& v = out.start.*(model::find_field(f.name)->member);
    v = std::clamp(v, f.lower, f.upper);  // e.g. a least-squares damping below Table 1's floor
    const double scale = std::max(std::abs(v), 1e-3 * (f.upper - f.lower));
    free.push_back({model::find_field(f.name)->member, scale, f.lower, f.upper});
  }
  if (auto p = model::validate(out.start); !p.empty()) return Error{"fit: start: " + join_problems(p)};
  const auto segments = make_segments(data, o.segment, o.residual_step);
  if (segments.empty()) return Error{"fit: every recording is shorter than one segment (" + format_number(o.segment) + " s)"};

  std::vector<double> q(free.size());
  for (std::size_t i = 0; i < free.size(); ++i) q[i] = out.start.*free[i].member / free[i].scale;
  ceres::Problem problem;
  for (const Segment& s : segments) {
    auto* cost = new ceres::DynamicNumericDiffCostFunction<SegmentCost, ceres::CENTRAL>(
        new SegmentCost(s, out.start, free));
    cost->AddParameterBlock(static_cast<int>(free.size()));
    cost->SetNumResiduals(static_cast<int>(s.residuals()));
    problem.AddResidualBlock(cost, nullptr, q.data());
    out.residuals += s.residuals();
  }
  for (std::size_t i = 0; i < free.size(); ++i) {
    problem.SetParameterLowerBound(q.data(), static_cast<int>(i), free[i].lower / free[i].scale);
    problem.SetParameterUpperBound(q.data(), static_cast<int>(i), free[i].upper / free[i].scale);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &out.cost_start, nullptr, nullptr, nullptr);
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return Error{"fit: Ceres failed: " + summary.message};
  out.cost_final = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.termination = summary.BriefReport();
  out.fitted = with(out.start, free, q.data());
  for (std::size_t i = 0; i < free.size(); ++i) {
    const double v = out.fitted.*free[i].member, tol = 1e-6 * (free[i].upper - free[i].lower);
    if (v <= free[i].lower + tol || v >= free[i].upper - tol) out.at_bound.push_back(o.free[i].name);
  }
  out.error_start = trajectory_error(data, out.start, o.segment, o.residual_step);
  out.error_final = trajectory_error(data, out.fitted, o.segment, o.residual_step);

  // Ceres' Jacobian in q = p / scale.
  ceres::CRSMatrix J;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &J);
  out.jacobian.assign(static_cast<std::size_t>(J.num_rows) * free.size(), 0.0);
  for (int r = 0; r < J.num_rows; ++r)
    for (int k = J.rows[r]; k < J.rows[r + 1]; ++k)
      out.jacobian[static_cast<std::size_t>(r) * free.size() + J.cols[k]] = J.values[k];
  for (const auto& f : free) out.scales.push_back(f.scale);
  return out;
}

}  // namespace rdip::sysid
