// Subcommands of shearjam-worker and shearjam; each returns the process exit status
// (0 ok, 1 failure, 2 bad usage, 3 worker stopped at its time limit) and prints usage errors as
// one line on stderr. argv[0] is the subcommand's name.
#pragma once

namespace sj::worker {
int cmd_run(int argc, char** argv);     // run JOB.json --out RESULT.h5 [--threads T] [--init CONFIG.h5]
int cmd_forces(int argc, char** argv);  // forces CONFIG.h5 --out OUT.h5 [--mu MU] [--gamma-dot G] [--contact JSON]
int cmd_serve(int argc, char** argv);   // --server URL [--token-file F] [--threads T] [--once] ...
int cmd_fit(int argc, char** argv);     // fit POINTS.csv --model ... (shearjam only)
}  // namespace sj::worker
