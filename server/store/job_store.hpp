// JobStore: the queue's persistent state (jobs, campaigns, leases, streamed series, fits) behind
// an interface, so handlers never see SQL (docs/service.md describes the lease protocol).
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace sj::server {

// The five states of spec/interfaces.md; stored as these strings.
inline constexpr const char* kStatuses[] = {"queued", "running", "done", "failed", "cancelled"};
bool is_status(const std::string& s);

struct NewJob {
  std::string key;        // sj::spec::canonical_key: the dedupe identity
  nlohmann::json spec;    // canonical spec without "campaign" (a job may be in several)
  std::string campaign;   // empty: none
  double phi = 0, gamma_dot = 0, mu = 0;
  int64_t N = 0;
  std::string method;
  int64_t seed = 0;
  std::string engine_version;  // empty: the store's default (the running engine's)
  int64_t priority = 0;        // claims take the highest first; not part of the key
  std::optional<double> cost;  // sj::spec::estimated_particle_steps (claim filter)
};

struct SubmitOutcome {
  int64_t id = 0;
  std::string status;
  bool duplicate = false;
};

struct JobRecord {
  int64_t id = 0;
  std::string key;
  nlohmann::json spec;
  std::vector<std::string> campaigns;
  std::string status;
  int64_t attempts = 0;
  double progress = 0;           // 0..1 of the job's total strain
  nlohmann::json running;        // latest heartbeat's running averages (null before the first)
  nlohmann::json summary;        // the worker's result summary (null unless done)
  std::optional<std::string> error;
  std::optional<std::string> worker;
  double created = 0, updated = 0;
  std::optional<double> finished;
  std::string engine_version;  // submitted under (part of its protocol)
  int64_t priority = 0;
  int64_t handbacks = 0;       // infrastructure hand-backs (release, unheard leases): no attempt
};

struct JobFilter {
  std::optional<std::string> status, campaign;
  std::optional<double> updated_since;  // jobs changed strictly after this time (for polling)
  int64_t limit = 100, offset = 0;
};

struct JobPage {
  std::vector<JobRecord> jobs;
  int64_t total = 0;  // matching jobs, ignoring limit/offset
};

struct Lease {
  int64_t job_id = 0;
  std::string token;   // proves the holder in every later worker call
  int64_t attempt = 0;
  nlohmann::json spec;
  double expires = 0;                        // wall time, for display (expiry is monotonic)
  std::optional<double> estimated_particle_steps;
};

// Which queued jobs a worker may be handed (docs/service.md "Claim"); unset: any.
struct ClaimFilter {
  std::optional<std::string> engine_version;  // only jobs submitted under this version
  std::optional<double> max_particle_steps;   // only jobs estimated at most this costly
};

struct RequeueOutcome {
  bool found = false;
  bool requeued = false;
  std::string status;  // after the call
};

// What a lease holder is told: go on, stop because the job was cancelled, or stop because the
// lease is no longer theirs (expired and handed to another worker, or the job was finished).
// kDone: the job is done under this very lease (a retried complete or upload: answer success).
enum class LeaseState { kOk, kCancelled, kLost, kNotFound, kDone };

struct Heartbeat {
  double progress = 0;
  nlohmann::json running;                       // free-form running averages, stored as given
  std::vector<std::pair<int64_t, nlohmann::json>> series;  // (block index, row) to upsert
};

// A finished job as seen by the points aggregation.
struct DoneJob {
  int64_t id = 0;
  double phi = 0, gamma_dot = 0, mu = 0;
  int64_t N = 0;
  std::string method;
  int64_t seed = 0;
  nlohmann::json summary;
  nlohmann::json spec;         // the stored canonical spec (campaign removed)
  std::string engine_version;  // the engine version it was submitted under
};

struct FitRecord {
  int64_t id = 0;
  std::string campaign;  // "" = all jobs
  std::string kind;      // "jammed_fraction", "scaling/A", ...
  nlohmann::json request, result, points;
  double computed = 0;
  std::string origin = "user";  // "auto": the debounced refit; "user": POST /api/fits
  std::string status = "ok";    // "ok": converged; "failed": did not converge or could not run
  std::vector<int64_t> jobs;    // the done jobs behind its points
  std::string fingerprint;      // of the points it was given (stale when today's differ)
  std::string protocol;         // protocol id of its points ("" when none)
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  // All or nothing: one transaction. A key already stored (or earlier in the batch) returns that
  // job with duplicate = true and attaches the new campaign to it.
  virtual std::vector<SubmitOutcome> submit(const std::vector<NewJob>& jobs) = 0;
  virtual std::optional<JobRecord> get(int64_t id) = 0;
  virtual JobPage list(const JobFilter& filter) = 0;
  // Queued or running jobs become cancelled; returns the status after the call, nullopt if no job.
  virtual std::optional<std::string> cancel(int64_t id) = 0;

  // Atomically hands the first queued job (priority DESC, id ASC) that passes `filter` to
  // `worker`, after requeueing expired leases.
  virtual std::optional<Lease> claim(const std::string& worker, const ClaimFilter& filter = {}) = 0;
  virtual LeaseState check_lease(int64_t id, const std::string& token) = 0;
  // Extends the lease and records progress and series rows (only while kOk).
  virtual LeaseState heartbeat(int64_t id, const std::string& token, const Heartbeat& hb) = 0;
  // Records the digest of the result uploaded under this lease (kOk), so that a retried
  // complete can tell that the file already in place is this lease's.
  virtual LeaseState record_upload(int64_t id, const std::string& token,
                                   const std::string& digest) = 0;
  // The digest recorded under this lease, if the lease still holds (or finished) the job.
  virtual std::optional<std::string> upload_digest(int64_t id, const std::string& token) = 0;
  // Marks done with its summary; the full series replaces what was streamed. Idempotent: a job
  // already done under this lease answers kDone and is left as it is.
  virtual LeaseState complete(int64_t id, const std::string& token, const nlohmann::json& summary,
                              const std::vector<nlohmann::json>& series) = 0;
  // retry: back to the queue if attempts remain; otherwise (or !retry) failed with `error`.
  virtual LeaseState fail(int64_t id, const std::string& token, const std::string& error,
                          bool retry) = 0;
  // An infrastructure hand-back (signal, time limit, shutdown): queued again at once, the
  // attempt not spent, handbacks + 1.
  virtual LeaseState release(int64_t id, const std::string& token, const std::string& reason,
                             bool checkpointed) = 0;
  // Expired leases go back to the queue, or to failed after max attempts. A lease never heard
  // (no heartbeat since its claim or the server's start) is a hand-back and spends no attempt.
  // Returns how many.
  virtual int64_t requeue_expired() = 0;
  // A failed or cancelled job back to queued with attempts 0 and no error.
  virtual RequeueOutcome requeue(int64_t id) = 0;

  virtual std::vector<nlohmann::json> series(int64_t id) = 0;
  virtual std::vector<DoneJob> done_jobs(const std::optional<std::string>& campaign) = 0;
  // Bumps whenever a job of the campaign (or any, for "") finishes: lets fits notice new points.
  virtual int64_t done_count(const std::optional<std::string>& campaign) = 0;
  virtual std::vector<std::string> campaigns() = 0;

  virtual int64_t save_fit(const FitRecord& fit) = 0;
  // The newest fit of each kind, of any origin or of one ("auto"/"user").
  virtual std::vector<FitRecord> latest_fits(const std::string& campaign,
                                             const std::optional<std::string>& origin) = 0;
  // Fits of one origin, newest first.
  virtual std::vector<FitRecord> fits(const std::string& campaign, const std::string& origin,
                                      int64_t limit) = 0;
  virtual std::optional<FitRecord> get_fit(int64_t id) = 0;
};

}  // namespace sj::server
