#include "tasks/mpi/mpi_dispatch.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "engine/core/error.h"
#include "tasks/ensemble/job_runner.h"

#ifdef FPS_HAVE_MPI
// Only MPI's C API: keep OpenMPI's / MPICH's deprecated C++ bindings (a separate library) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace fps::tasks {

namespace fs = std::filesystem;

namespace {

// The launcher's rank / size from the environment (OpenMPI, then PMI/PMIx launchers); -1 if absent.
long EnvLong(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::strtol(v, nullptr, 10) : -1;
}
bool LaunchedByMpirun() {
  return EnvLong("OMPI_COMM_WORLD_SIZE") > 0 || EnvLong("PMI_SIZE") > 0 || EnvLong("PMIX_RANK") >= 0;
}
[[maybe_unused]] long LauncherRank() {
  for (const char* n : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (EnvLong(n) >= 0) return EnvLong(n);
  return 0;
}

int g_rank = 0, g_size = 1;

}  // namespace

int MpiRank() { return g_rank; }
int MpiRanks() { return g_size; }

#ifdef FPS_HAVE_MPI

MpiScope::MpiScope() {
  if (!LaunchedByMpirun()) return;
  int already = 0;
  MPI_Initialized(&already);
  if (!already) MPI_Init(nullptr, nullptr);
  initialised_ = !already;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
}

MpiScope::~MpiScope() {
  if (initialised_) MPI_Finalize();
  g_rank = 0, g_size = 1;
}

void AbortOtherRanks(int code) {
  if (g_size > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

void AllreduceSum(std::vector<double>* values) {
  if (g_size <= 1) return;
  FPS_DEMAND(values->size() < static_cast<std::size_t>(INT_MAX), "Allreduce of " << values->size() << " values");
  MPI_Allreduce(MPI_IN_PLACE, values->data(), static_cast<int>(values->size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
}

void AllgatherDoubles(const double* send, int count, double* recv, const int* counts, const int* displs) {
  if (g_size <= 1) {
    std::copy(send, send + count, recv + displs[0]);
    return;
  }
  MPI_Allgatherv(send, count, MPI_DOUBLE, recv, counts, displs, MPI_DOUBLE, MPI_COMM_WORLD);
}

namespace {

constexpr int kTagWork = 1;    // rank 0 → worker: int64 job index, −1 = no more work
constexpr int kTagResult = 2;  // worker → rank 0: a packed result (job −1: "ready")
// Rank 0 checks its own run and its mailbox this often while idle: far below a run's length, far
// above the cost of a probe.
constexpr auto kPollInterval = std::chrono::milliseconds(2);

void PutBytes(std::string* b, const void* p, std::size_t n) { b->append(static_cast<const char*>(p), n); }
template <class T>
void Put(std::string* b, T v) {
  PutBytes(b, &v, sizeof v);
}
template <class T>
T Get(const std::string& b, std::size_t* at) {
  T v;
  FPS_DEMAND(*at + sizeof v <= b.size(), "truncated MPI result message");
  std::memcpy(&v, b.data() + *at, sizeof v);
  *at += sizeof v;
  return v;
}

std::string ReadWhole(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// [int64 job][int64 exit code][double wall s][int64 files]{[int64 name bytes][name][int64 bytes][data]}
std::string PackResult(long job, int code, double wall_s, const fs::path& dir) {
  std::string b;
  Put<std::int64_t>(&b, job);
  Put<std::int64_t>(&b, code);
  Put<double>(&b, wall_s);
  std::vector<fs::path> files;
  if (job >= 0)
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  Put<std::int64_t>(&b, static_cast<std::int64_t>(files.size()));
  for (const auto& f : files) {
    const std::string name = f.filename().string(), data = ReadWhole(f);
    Put<std::int64_t>(&b, static_cast<std::int64_t>(name.size()));
    PutBytes(&b, name.data(), name.size());
    Put<std::int64_t>(&b, static_cast<std::int64_t>(data.size()));
    PutBytes(&b, data.data(), data.size());
  }
  FPS_DEMAND(b.size() < static_cast<std::size_t>(INT_MAX),
             "a job's files (" << b.size() << " bytes) exceed one MPI message (2 GiB)");
  return b;
}

// Writes the files of a packed result into dir: each as .part then renamed, summary.json last.
void UnpackFiles(const std::string& b, std::size_t at, const std::string& dir) {
  const auto n = Get<std::int64_t>(b, &at);
  fs::create_directories(dir);
  std::vector<std::pair<std::string, std::pair<std::size_t, std::size_t>>> files;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto len = static_cast<std::size_t>(Get<std::int64_t>(b, &at));
    std::string name(b.data() + at, len);
    at += len;
    const auto size = static_cast<std::size_t>(Get<std::int64_t>(b, &at));
    FPS_DEMAND(at + size <= b.size(), "truncated MPI result message");
    files.push_back({name, {at, size}});
    at += size;
  }
  std::stable_partition(files.begin(), files.end(), [](const auto& f) { return f.first != "summary.json"; });
  for (const auto& [name, span] : files) {
    const fs::path final_path = fs::path(dir) / name, part = final_path.string() + ".part";
    {
      std::ofstream f(part, std::ios::binary);
      f.write(b.data() + span.first, static_cast<std::streamsize>(span.second));
      if (!f) throw std::runtime_error("cannot write " + part.string());
    }
    fs::rename(part, final_path);
  }
}

void SendWork(int rank, std::int64_t job) { MPI_Send(&job, 1, MPI_INT64_T, rank, kTagWork, MPI_COMM_WORLD); }

void Worker(const std::vector<Job>& jobs, const DispatchOptions& o) {
  const char* tmp = std::getenv("TMPDIR");
  const fs::path scratch = fs::path(tmp && *tmp ? tmp : "/tmp") /
                           ("fpsflow_rank" + std::to_string(g_rank) + "_" + std::to_string(getpid()));
  std::string msg = PackResult(-1, 0, 0.0, scratch);
  for (;;) {
    MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_BYTE, 0, kTagResult, MPI_COMM_WORLD);
    std::int64_t job = -1;
    MPI_Recv(&job, 1, MPI_INT64_T, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (job < 0) break;
    const fs::path dir = scratch / ("job_" + std::to_string(job));
    std::error_code ec;
    fs::remove_all(dir, ec);
    const auto t0 = std::chrono::steady_clock::now();
    const int code = RunJob(o.self_exe, jobs[static_cast<std::size_t>(job)], dir.string(), o.threads);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    msg = PackResult(static_cast<long>(job), code, wall, dir);
    fs::remove_all(dir, ec);
  }
  std::error_code ec;
  fs::remove_all(scratch, ec);
}

}  // namespace

std::vector<JobOutcome> DispatchMpi(const std::vector<Job>& jobs, const DispatchOptions& o) {
  if (g_rank != 0) {
    Worker(jobs, o);
    return {};
  }
  std::vector<JobOutcome> out(jobs.size());
  std::deque<std::size_t> queue;
  for (std::size_t i : LongestFirst(jobs)) {
    if (JobCompleted(jobs[i])) out[i].skipped = true;
    else queue.push_back(i);
  }
  auto take = [&]() {
    const std::size_t i = queue.front();
    queue.pop_front();
    std::error_code ec;
    fs::remove_all(jobs[i].dir, ec);  // never mix a stale directory's files with the new run's
    return i;
  };
  auto report = [&](std::size_t i) {
    if (o.verbose)
      std::fprintf(stderr, "fpsflow: %s: %s (%.2f s, rank %d)\n", jobs[i].label.c_str(),
                   out[i].exit_code == 0 ? "completed" : ("exit " + std::to_string(out[i].exit_code)).c_str(),
                   out[i].wall_s, out[i].rank);
  };
  int workers = g_size - 1;
  pid_t own = -1;
  std::size_t own_job = 0;
  auto own_start = std::chrono::steady_clock::now();
  for (;;) {
    bool busy = false;
    if (own < 0 && !queue.empty()) {
      own_job = take();
      if (o.verbose) std::fprintf(stderr, "fpsflow: %s ... (rank 0)\n", jobs[own_job].label.c_str());
      own_start = std::chrono::steady_clock::now();
      own = StartJob(o.self_exe, jobs[own_job], jobs[own_job].dir, o.threads);
      if (own < 0) out[own_job].exit_code = -1, report(own_job);
      busy = true;
    }
    int code = 0;
    if (own >= 0 && WaitJob(own, false, &code)) {
      out[own_job].exit_code = code;
      out[own_job].wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - own_start).count();
      out[own_job].rank = 0;
      report(own_job);
      own = -1;
      busy = true;
    }
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      int count = 0;
      MPI_Get_count(&st, MPI_BYTE, &count);
      std::string b(static_cast<std::size_t>(count), '\0');
      MPI_Recv(b.data(), count, MPI_BYTE, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      std::size_t at = 0;
      const auto job = Get<std::int64_t>(b, &at);
      const auto exit_code = Get<std::int64_t>(b, &at);
      const double wall = Get<double>(b, &at);
      if (job >= 0) {
        const auto i = static_cast<std::size_t>(job);
        UnpackFiles(b, at, jobs[i].dir);
        out[i].exit_code = static_cast<int>(exit_code);
        out[i].wall_s = wall;
        out[i].rank = st.MPI_SOURCE;
        report(i);
      }
      if (!queue.empty()) {
        const std::size_t i = take();
        if (o.verbose) std::fprintf(stderr, "fpsflow: %s ... (rank %d)\n", jobs[i].label.c_str(), st.MPI_SOURCE);
        SendWork(st.MPI_SOURCE, static_cast<std::int64_t>(i));
      } else {
        SendWork(st.MPI_SOURCE, -1);
        --workers;
      }
      busy = true;
    }
    if (workers == 0 && own < 0 && queue.empty()) break;
    if (!busy) std::this_thread::sleep_for(kPollInterval);
  }
  return out;
}

#else  // !FPS_HAVE_MPI

MpiScope::MpiScope() {
  if (!LaunchedByMpirun() || LauncherRank() == 0) return;
  std::fprintf(stderr, "fpsflow: built without MPI: rank %ld does nothing, rank 0 runs every job\n", LauncherRank());
  should_exit_ = true;
}
MpiScope::~MpiScope() = default;

void AbortOtherRanks(int) {}
void AllreduceSum(std::vector<double>*) {}
void AllgatherDoubles(const double* send, int count, double* recv, const int*, const int* displs) {
  std::copy(send, send + count, recv + displs[0]);
}

std::vector<JobOutcome> DispatchMpi(const std::vector<Job>& jobs, const DispatchOptions& o) {
  return DispatchSerial(jobs, o);
}

#endif

}  // namespace fps::tasks
