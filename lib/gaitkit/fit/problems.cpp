#include "gaitkit/fit/problems.h"

#include "gaitkit/io/error.h"

namespace gaitkit::fit {

FitResult fit(ProblemKind problem, const std::vector<Log>& logs, const FitOptions& opt) {
  if (logs.empty()) throw InputError("no log given");
  switch (problem) {
    case ProblemKind::Lpf: return fit_lpf(logs, opt.common, opt.lpf);
    case ProblemKind::Poles: return fit_poles(logs, opt.common, opt.feedback);
    default: return fit_joint(logs, opt.common, opt.feedback, opt.joint);
  }
}

}  // namespace gaitkit::fit
