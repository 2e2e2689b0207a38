// Adaptive back end of sim::simulate: SUNDIALS CVODES (CVODE plus quadratures) with error control,
// stopping exactly at every control breakpoint, and root finding that locates the model's kinks
// (torque saturation, friction sign) so that each step integrates one smooth branch.

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdlib>
#include <limits>
#include <memory>
#include <string>

#include "simulate_internal.hpp"

namespace vsaopt::sim::detail {
namespace {

using ConstMap = Eigen::Map<const Vector>;
using Map = Eigen::Map<Vector>;
using model::Matrix;

/// What the CVODE callbacks need: the model, the control on the current segment and the branch.
struct Callbacks {
  const model::Dynamics* model = nullptr;
  const SimOptions* options = nullptr;
  double t0 = 0.0;
  Vector u0, rate, u, x;
  model::Mode mode;
  Matrix fu;
  int n_events = 0;
  std::string last_error;
  long rhs_calls = 0;
  bool timed_out = false;  ///< the deadline passed: rhs refused to go on

  void set_time(double t) { u = u0 + (t - t0) * rate; }
};

int rhs(double t, N_Vector y, N_Vector ydot, void* data) {
  auto& cb = *static_cast<Callbacks*>(data);
  if (++cb.rhs_calls % kDeadlineCheckEvery == 0 && cb.options->deadline.passed()) {
    cb.timed_out = true;
    return -1;  // unrecoverable: CVode returns CV_RHSFUNC_FAIL at once
  }
  cb.set_time(t);
  const long n = N_VGetLength_Serial(y);
  Map out(N_VGetArrayPointer(ydot), n);
  cb.model->f(ConstMap(N_VGetArrayPointer(y), n), cb.u, cb.mode, out);
  return out.allFinite() ? 0 : 1;  // a positive value asks CVODE to retry with a smaller step
}

int jacobian(double t, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* data, N_Vector, N_Vector,
             N_Vector) {
  auto& cb = *static_cast<Callbacks*>(data);
  cb.set_time(t);
  const long n = N_VGetLength_Serial(y);
  Eigen::Map<Matrix> fx(SUNDenseMatrix_Data(jac), n, n);  // column-major, like Eigen
  cb.model->jacobians(ConstMap(N_VGetArrayPointer(y), n), cb.u, cb.mode, fx, cb.fu);
  return 0;
}

int roots(double t, N_Vector y, double* g, void* data) {
  auto& cb = *static_cast<Callbacks*>(data);
  cb.set_time(t);
  const long n = N_VGetLength_Serial(y);
  const ConstMap x(N_VGetArrayPointer(y), n);
  if (cb.n_events > 0) cb.model->events(x, cb.u, cb.mode, Map(g, cb.n_events));
  if (cb.options->watch) {
    cb.x = x;
    for (int i = 0; i < cb.options->watch_count(); ++i)
      g[cb.n_events + i] = cb.options->watch_value(i, cb.x, cb.u);
  }
  return 0;
}

int quadrature_rhs(double t, N_Vector y, N_Vector qdot, void* data) {
  auto& cb = *static_cast<Callbacks*>(data);
  cb.set_time(t);
  cb.x = ConstMap(N_VGetArrayPointer(y), N_VGetLength_Serial(y));
  cb.options->quadrature.integrand(cb.x, cb.u, cb.rate, cb.mode,
                                   Map(N_VGetArrayPointer(qdot), N_VGetLength_Serial(qdot)));
  return 0;
}

void silent_error_handler(int code, const char* module, const char* function, char* msg,
                          void* data) {
  if (code >= 0) return;  // warnings
  static_cast<Callbacks*>(data)->last_error = std::string(module) + "/" + function + ": " + msg;
}

/// CVODES' name of a return flag (it hands out a malloc'ed string).
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string out = name ? name : "unknown flag";
  std::free(name);
  return out;
}

/// RAII ownership of every SUNDIALS object of one run.
struct Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, q = nullptr, abs_tol = nullptr;
  SUNMatrix jac = nullptr;
  SUNLinearSolver ls = nullptr;
  void* mem = nullptr;
  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (ls) SUNLinSolFree(ls);
    if (jac) SUNMatDestroy(jac);
    if (q) N_VDestroy(q);
    if (abs_tol) N_VDestroy(abs_tol);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

}  // namespace

SimResult simulate_adaptive(const model::Dynamics& model, const Vector& x0,
                            const ControlSchedule& control, const SimOptions& options) {
  SimResult result;
  const int n = model.state_dim();
  const int m = model.input_dim();
  const int nq = options.quadrature.size;
  Callbacks cb;
  cb.model = &model;
  cb.options = &options;
  cb.n_events = model.event_count();
  cb.fu.resize(n, m);
  cb.x.resize(n);
  const int n_roots = cb.n_events + options.watch_count();

  auto fail = [&](const std::string& why) {
    result.ok = false;
    result.message = why + (cb.last_error.empty() ? "" : " (" + cb.last_error + ")");
    return result;
  };

  Cvode cv;
  if (SUNContext_Create(nullptr, &cv.ctx) != 0) return fail("cannot create a SUNDIALS context");
  cv.y = N_VNew_Serial(n, cv.ctx);
  Map(N_VGetArrayPointer(cv.y), n) = x0;
  cv.mem = CVodeCreate(options.multistep == Multistep::bdf ? CV_BDF : CV_ADAMS, cv.ctx);
  CVodeSetErrHandlerFn(cv.mem, silent_error_handler, &cb);
  if (CVodeInit(cv.mem, rhs, 0.0, cv.y) != CV_SUCCESS) return fail("CVodeInit failed");
  CVodeSetUserData(cv.mem, &cb);
  if (options.error_controlled_states > 0 && options.error_controlled_states < n) {
    // States beyond the controlled ones get an absolute tolerance so large that their weight in
    // CVODES' error norm vanishes.
    cv.abs_tol = N_VNew_Serial(n, cv.ctx);
    Map w(N_VGetArrayPointer(cv.abs_tol), n);
    w.setConstant(1e100);
    w.head(options.error_controlled_states).setConstant(options.abs_tol);
    CVodeSVtolerances(cv.mem, options.rel_tol, cv.abs_tol);
  } else {
    CVodeSStolerances(cv.mem, options.rel_tol, options.abs_tol);
  }
  CVodeSetMaxNumSteps(cv.mem, options.max_steps);
  cv.jac = SUNDenseMatrix(n, n, cv.ctx);
  cv.ls = SUNLinSol_Dense(cv.y, cv.jac, cv.ctx);
  CVodeSetLinearSolver(cv.mem, cv.ls, cv.jac);
  CVodeSetJacFn(cv.mem, jacobian);
  if (n_roots > 0) CVodeRootInit(cv.mem, n_roots, roots);
  if (nq > 0) {
    cv.q = N_VNew_Serial(nq, cv.ctx);
    N_VConst(0.0, cv.q);
    CVodeQuadInit(cv.mem, quadrature_rhs, cv.q);
    CVodeSetQuadErrCon(cv.mem, SUNTRUE);
    CVodeQuadSStolerances(cv.mem, options.rel_tol, options.abs_tol);
  }

  const double t_f = control.final_time();
  std::vector<double> grid = uniform_grid(t_f, options.samples);
  SampleRecorder rec(result.trajectory, grid, n, m, nq);
  const int last = options.samples - 1;
  Vector x = x0;
  Vector quad = Vector::Zero(nq);
  std::vector<int> found(static_cast<std::size_t>(std::max(n_roots, 1)));
  int j = 0;
  int event_total = 0;
  result.breakpoint_states.push_back(x);
  auto steps_so_far = [&] {
    long s = 0;
    CVodeGetNumSteps(cv.mem, &s);
    return s;
  };

  for (int k = 0; k < control.segment_count(); ++k) {
    const double t0 = control.start(k);
    const double t1 = control.end(k);
    cb.t0 = t0;
    cb.u0 = control.value(k);
    cb.rate = control.rate(k);
    cb.u = cb.u0;
    cb.mode = model.mode_at(x, cb.u);  // inputs jump at breakpoints, so the branch may too
    auto restart = [&](double t) {
      Map(N_VGetArrayPointer(cv.y), n) = x;
      CVodeReInit(cv.mem, t, cv.y);
      if (nq > 0) {
        Map(N_VGetArrayPointer(cv.q), nq) = quad;
        CVodeQuadReInit(cv.mem, cv.q);
      }
      CVodeSetStopTime(cv.mem, t1);
    };
    if (k > 0) result.steps += steps_so_far();
    restart(t0);
    for (; j < last && grid[static_cast<std::size_t>(j)] <= t0; ++j) rec.record(j, x, cb.u, &quad);

    double t = t0;
    while (t < t1) {
      const bool to_sample = j < last && grid[static_cast<std::size_t>(j)] < t1;
      const double t_out = to_sample ? grid[static_cast<std::size_t>(j)] : t1;
      // A sample or breakpoint within rounding of t (sums of interval lengths rarely land
      // exactly on a grid point): CVODES refuses such a step (CV_TOO_CLOSE); the state there
      // is the current one to working precision.
      if (t_out - t <= 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, t_out)) {
        if (!to_sample) break;
        rec.record(j, x, cb.u0 + (t - t0) * cb.rate, &quad);
        ++j;
        continue;
      }
      const int flag = CVode(cv.mem, t_out, cv.y, &t, CV_NORMAL);
      if (flag < 0 && cb.timed_out) {
        result.timed_out = true;
        result.message = out_of_time(options.deadline, t);
        return result;
      }
      if (flag < 0)
        return fail("integration failed at t = " + std::to_string(t) + " s: " + flag_name(flag));
      x = Map(N_VGetArrayPointer(cv.y), n);
      if (!x.allFinite()) return fail("state became non-finite at t = " + std::to_string(t) + " s");
      if (nq > 0) {
        double tq = 0.0;
        CVodeGetQuad(cv.mem, &tq, cv.q);
        quad = Map(N_VGetArrayPointer(cv.q), nq);
      }
      if (flag == CV_ROOT_RETURN) {
        CVodeGetRootInfo(cv.mem, found.data());
        bool branch_changed = false;
        for (int i = 0; i < n_roots; ++i) {
          if (found[static_cast<std::size_t>(i)] == 0) continue;
          Crossing c{t, i, found[static_cast<std::size_t>(i)], x};
          if (i < cb.n_events) {
            model.on_event(i, c.direction, cb.mode);
            result.events.push_back(std::move(c));
            branch_changed = true;
          } else {
            c.index = i - cb.n_events;
            result.watch_crossings.push_back(std::move(c));
          }
        }
        if (branch_changed) {
          if (++event_total > options.max_events)
            return fail("more than " + std::to_string(options.max_events) +
                        " model events: the branches chatter near t = " + std::to_string(t) + " s");
          result.steps += steps_so_far();
          restart(t);  // the new branch is a new smooth problem
        }
        continue;
      }
      if (to_sample && t == t_out) {
        rec.record(j, x, cb.u0 + (t - t0) * cb.rate, &quad);
        ++j;
      }
      if (flag == CV_TSTOP_RETURN) break;
    }
    result.breakpoint_states.push_back(x);
  }
  result.steps += steps_so_far();
  const int k_last = control.segment_count() - 1;
  rec.record(last, x, control.value(k_last) + (t_f - control.start(k_last)) * control.rate(k_last),
             &quad);
  result.x_final = x;
  result.quadrature_final = quad;
  result.ok = true;
  return result;
}

}  // namespace vsaopt::sim::detail
