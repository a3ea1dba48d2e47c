// The options of shearjam-server, declared once: CLI11 generates --help, accepts --flag=value and
// reads the SHEARJAM_* environment fallbacks. Adding an option is one line here plus its field.
#include "server/server_options.hpp"

#include <CLI/CLI.hpp>

#ifndef SJ_DEFAULT_WEB_ROOT
#define SJ_DEFAULT_WEB_ROOT "web-ui"
#endif

namespace sj::server {

void add_server_options(CLI::App& app, ServerOptions& o) {
  o.web_root = SJ_DEFAULT_WEB_ROOT;
  app.description(
      "Serves the shearjam job queue, results and fits over HTTP (docs/service.md).\n"
      "Data (SQLite file + HDF5 results) lives in --data DIR.");
  app.option_defaults()->always_capture_default();
  using CLI::Range;
  // Where it listens and keeps its data.
  app.add_option("--host", o.host, "address to bind (non-loopback needs a token or --insecure)");
  app.add_option("--port", o.port, "TCP port; 0: any free port")->check(Range(0, 65535))->envname("SHEARJAM_PORT");
  app.add_option("--port-file", o.port_file, "write the bound port to this file once listening");
  app.add_option("--data", o.data_dir, "data directory (shearjam.sqlite, results/, checkpoints/)")->envname("SHEARJAM_DATA");
  app.add_option("--web-root", o.web_root, "dashboard files served at /");
  app.add_option("--backup", o.backup_file, "copy --data's database to FILE online (SQLite backup), then exit");
  // Who may change state (docs/service.md "Security").
  app.add_option("--token-file", o.token_file, "admin token: required on every state-changing call")->envname("SHEARJAM_TOKEN_FILE");
  app.add_option("--worker-token-file", o.worker_token_file, "token also accepted on /api/worker/*");
  app.add_option("--submit-token-file", o.submit_token_file, "token also accepted for submit, cancel, requeue, fits");
  app.add_option("--allowed-host", o.allowed_hosts, "Host name accepted beside localhost and IP literals (repeatable; * for any)")->take_all();
  app.add_flag("--insecure", o.insecure, "allow a non-loopback bind although some routes need no token");
  // Queue and fits.
  app.add_option("--lease-seconds", o.lease_seconds, "a worker's lease on its job")->check(Range(0.1, 1e6));
  app.add_option("--max-attempts", o.max_attempts, "attempts before a job fails for good")->check(Range(1, 1000));
  app.add_option("--fit-debounce", o.fit_debounce, "seconds of quiet before an automatic refit")->check(Range(0.0, 1e5));
  app.add_option("--fit-max-wait", o.fit_max_wait, "latest refit after the first new point (s)")->check(Range(0.0, 1e6));
  app.add_option("--auto-bootstrap", o.auto_bootstrap, "bootstrap resamples of each automatic refit")->check(Range(0, 10000));
  // Limits (docs/service.md "Limits").
  app.add_option("--max-body-bytes", o.limits.max_body_bytes, "JSON request bodies (413 beyond)")->check(Range(1024.0, 1e12));
  app.add_option("--max-upload-bytes", o.limits.max_upload_bytes, "result and checkpoint uploads (413 beyond)")->check(Range(1024.0, 1e13));
  app.add_option("--max-n", o.limits.max_n, "disks per job")->check(Range(4.0, 1e9));
  app.add_option("--max-strain", o.limits.max_strain, "strain_transient + strain_measure per job")->check(Range(0.0, 1e9));
  app.add_option("--max-batch", o.limits.max_batch, "jobs per POST /api/jobs")->check(Range(1.0, 1e7));
  // Capacity (docs/service.md "Capacity").
  app.add_option("--http-threads", o.http_threads, "connections served at once")->check(Range(1, 4096));
  app.add_option("--keep-alive-seconds", o.keep_alive_seconds, "idle keep-alive connection closed after")->check(Range(0, 3600));
  app.add_option("--keep-alive-max", o.keep_alive_max, "requests per keep-alive connection")->check(Range(1, 1000000));
  app.add_flag("--log", o.log_requests, "log one line per request");
}

}  // namespace sj::server
