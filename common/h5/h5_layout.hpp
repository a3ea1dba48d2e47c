// Reading and writing the HDF5 layout of spec/interfaces.md ("HDF5 layout"): /config, /series,
// /result, /forces, plus /checkpoint (resume data for interrupted jobs). Throws H5Error.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/dem/evaluate_forces.hpp"
#include "common/dem/run.hpp"
#include "common/dem/state.hpp"
#include "common/h5/h5_error.hpp"

namespace sj::h5 {

// Every write_* builds the file at PATH.tmp and renames it over PATH only when complete, so a
// crash or an error never leaves a half-written file under PATH (and never touches an old one).

// Who produced a result on which build (docs/hdf5.md "/provenance"); the same fields as the
// summary JSON's "provenance" object. Times are ISO 8601 UTC; resumes counts checkpoint resumes.
struct Provenance {
  std::string git_revision, build_type, build_flags, compiler;
  std::string host, worker, started, finished;
  int64_t threads = 0, resumes = 0;
};

// A job result: final /config, /series, /result attrs (summary + the job spec JSON text), and
// /provenance attrs when given.
void write_result(const std::string& path,
                  const dem::SystemState& final_state,
                  const std::vector<dem::SeriesRow>& series,
                  const dem::RunSummary& summary,
                  const std::string& job_spec_json,
                  double strain_transient,
                  const std::optional<Provenance>& provenance = std::nullopt);

// /provenance of a result; nullopt for files written without one (older results).
std::optional<Provenance> read_provenance(const std::string& path);

// /config of any result, checkpoint or --init file. Checks shapes and finiteness; names the
// offending dataset in the error.
dem::SystemState read_config(const std::string& path);
std::vector<dem::SeriesRow> read_series(const std::string& path);

// Carried from checkpoint to checkpoint so that the result's provenance covers the whole job:
// how often it was resumed so far and when its first run started (ISO 8601 UTC).
struct CheckpointHistory {
  int64_t resumes = 0;
  std::string started;
};

// Checkpoint = /config + /series so far + /checkpoint attrs (steps, strain_origin, job spec);
// /config carries the preparation's FIRE record (fire_iterations, fire_max_force,
// fire_converged) when the job started from a seeded packing, as in the result.
void write_checkpoint(const std::string& path,
                      const dem::SystemState& state,
                      const std::vector<dem::SeriesRow>& series,
                      int64_t steps,
                      double strain_origin,
                      const std::optional<dem::PreparationReport>& preparation,
                      const std::string& job_spec_json,
                      const CheckpointHistory& history = {});
struct Checkpoint {
  dem::SystemState state;
  dem::ResumePoint resume;
  std::string job_spec_json;
  CheckpointHistory history;  // zero/empty in checkpoints written before it existed
};
Checkpoint read_checkpoint(const std::string& path);

// Output of `shearjam-worker forces`: the input /config copied plus /forces.
void write_forces(const std::string& path,
                  const dem::SystemState& state,
                  const dem::ForceReport& report);

}  // namespace sj::h5
