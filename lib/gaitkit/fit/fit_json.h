#pragma once
// The gait-fit output document gaitkit.fit/1 (schemas/fit.schema.json) and the residual
// CSV.
//
// Document: "problem"; "lpf_cutoff_radps" and "poles" (each estimate {"value", "std"};
// value and std are null when the data does not identify the parameter; a complex pole
// has {"re", "im"} objects; poles sorted by real part); "delay_s" (lpf with --delay);
// "gains" {k1, k2, k3} (for the first log's omega); "identifiable" (bool per parameter,
// the names of "correlation"); "correlation" {"parameters": [...], "matrix": [[...]]} of
// the identified parameters; "cost", "iterations", "converged", "termination"
// {"type", "message"}; "logs" (per log: samples, push detection, residual RMS and robust
// scale per channel); "notes" (why a parameter is not identified, model assumptions).
//
// Residual CSV: one row per fitted sample of every log,
//   log,t_s,<ch>_meas_<unit>,<ch>_fit_<unit>,<ch>_res_<unit>,...
// with the channels of the problem (lpf fext_x/y/z [n] or pdis_x/y [m]; poles u_x/y, the
// feedback input d(p_cmd - p_ideal)/dt [mps]; joint zmp_cmd_x/y or zmp_x/y and/or com_x/y [m]).
#include <string>

#include "gaitkit/fit/problems.h"
#include "gaitkit/io/json.h"
#include "gaitkit/io/output.h"

namespace gaitkit::fit {

io::Json fit_to_json(const FitResult& r, const FitOptions& opt);
void write_residual_csv(const FitResult& r, io::OutputFile& out);

}  // namespace gaitkit::fit
