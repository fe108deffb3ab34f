#include "model/cvode_integrator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace rdip::model {

struct CvodeIntegrator::Impl {
  Coefficients h;
  CvodeOptions options;
  double u = 0.0;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  bool initialised = false;
  std::string setup_error;
  std::string last_message;  // CVODE's own words for its last error (instead of its stderr print)

  static void on_error(int, const char*, const char* function, char* msg, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    self->last_message = std::string(function) + ": " + msg;
  }

  static int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user_data) {
    const auto* self = static_cast<const Impl*>(user_data);
    const sunrealtype* v = N_VGetArrayPointer(y);
    const State x{v[0], v[1], v[2], v[3], v[4], v[5]};
    const State dx = derivative(self->h, x, self->u);
    sunrealtype* d = N_VGetArrayPointer(ydot);
    d[0] = dx.theta, d[1] = dx.alpha, d[2] = dx.beta;
    d[3] = dx.dtheta, d[4] = dx.dalpha, d[5] = dx.dbeta;
    return 0;
  }

  void store(const State& x) {
    sunrealtype* v = N_VGetArrayPointer(y);
    v[0] = x.theta, v[1] = x.alpha, v[2] = x.beta;
    v[3] = x.dtheta, v[4] = x.dalpha, v[5] = x.dbeta;
  }

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

CvodeIntegrator::CvodeIntegrator(const Coefficients& h, const CvodeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.h = h;
  s.options = options;
  if (SUNContext_Create(nullptr, &s.ctx) != 0) {
    s.setup_error = "CVODE: SUNContext_Create failed";
    return;
  }
  s.y = N_VNew_Serial(6, s.ctx);
  s.mem = CVodeCreate(options.method == CvodeOptions::Method::kBdf ? CV_BDF : CV_ADAMS, s.ctx);
  s.A = SUNDenseMatrix(6, 6, s.ctx);
  s.LS = SUNLinSol_Dense(s.y, s.A, s.ctx);
  if (!s.y || !s.mem || !s.A || !s.LS) {
    s.setup_error = "CVODE: allocation failed";
    return;
  }
  CVodeSetErrHandlerFn(s.mem, &Impl::on_error, &s);
}

CvodeIntegrator::~CvodeIntegrator() = default;

Status CvodeIntegrator::restart(double t, const State& x, double u) {
  Impl& s = *impl_;
  if (!s.setup_error.empty()) return Error{s.setup_error};
  s.u = u;
  s.store(x);
  if (!s.initialised) {
    if (CVodeInit(s.mem, &Impl::rhs, t, s.y) != CV_SUCCESS) return Error{"CVODE: CVodeInit failed"};
    if (CVodeSStolerances(s.mem, s.options.rtol, s.options.atol) != CV_SUCCESS)
      return Error{"CVODE: tolerances rejected (rtol " + std::to_string(s.options.rtol) + ", atol " +
                   std::to_string(s.options.atol) + ")"};
    CVodeSetUserData(s.mem, &s);
    if (CVodeSetLinearSolver(s.mem, s.LS, s.A) != CV_SUCCESS)
      return Error{"CVODE: CVodeSetLinearSolver failed"};
    CVodeSetMaxNumSteps(s.mem, s.options.max_steps);
    if (CVodeSetMaxOrd(s.mem, s.options.max_order) != CV_SUCCESS)
      return Error{"CVODE: max_order rejected (" + std::to_string(s.options.max_order) + ")"};
    s.initialised = true;
  } else if (CVodeReInit(s.mem, t, s.y) != CV_SUCCESS) {
    return Error{"CVODE: CVodeReInit failed at t = " + std::to_string(t)};
  }
  return Status::Ok();
}

Status CvodeIntegrator::advance(double t_out, State& x) {
  Impl& s = *impl_;
  if (!s.initialised) return Error{"CVODE: advance() before restart()"};
  CVodeSetStopTime(s.mem, t_out);
  sunrealtype t = 0;
  const int flag = CVode(s.mem, t_out, s.y, &t, CV_NORMAL);
  if (flag < 0) {
    char* name = CVodeGetReturnFlagName(flag);
    char when[32];
    std::snprintf(when, sizeof when, "%.10g", t);
    std::string msg = std::string("CVODE failed at t = ") + when + " s: " + name;
    std::free(name);  // CVodeGetReturnFlagName allocates its result
    if (!s.last_message.empty()) msg += " (" + s.last_message + ")";
    return Error{msg};
  }
  const sunrealtype* v = N_VGetArrayPointer(s.y);
  x = {v[0], v[1], v[2], v[3], v[4], v[5]};
  return Status::Ok();
}

}  // namespace rdip::model
