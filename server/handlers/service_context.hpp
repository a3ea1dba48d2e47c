// What every handler may use: the store, the blob files, the limits, the fit service and the
// cache of expensive reads.
#pragma once
#include <cstddef>
#include <cstdint>

#include "server/store/blob_store.hpp"
#include "server/store/job_store.hpp"

namespace sj::server {

class FitService;
class ReadCache;

// Per-job and per-request bounds that keep one job within sane memory and time (configurable).
struct ServiceLimits {
  size_t max_body_bytes = 16u << 20;     // JSON request bodies (413 beyond)
  size_t max_upload_bytes = 1u << 30;    // result and checkpoint uploads
  int64_t max_n = 200000;                // disks per job
  double max_strain = 1000;              // strain_transient + strain_measure per job
  size_t max_batch = 10000;              // jobs per POST /api/jobs
};

struct ServiceContext {
  JobStore& store;
  BlobStore& blobs;
  ServiceLimits limits;
  double lease_seconds = 60;
  FitService* fits = nullptr;  // null: no automatic refits
  ReadCache* cache = nullptr;  // null: /api/points and /api/fits computed at every request
};

}  // namespace sj::server
