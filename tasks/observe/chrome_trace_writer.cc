#include "tasks/observe/chrome_trace_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "engine/core/error.h"
#include "tasks/observe/task_recorder.h"

namespace fps::tasks {

namespace {

// Rows of the trace viewer that are not thread slots.
constexpr int kPhaseTid = 1000000;
constexpr int kStepTid = 1000001;

// JSON string body: quote, backslash and control characters escaped (labels come from callers).
void WriteEscaped(std::FILE* f, const char* s) {
  for (; *s != '\0'; ++s) {
    const unsigned char c = static_cast<unsigned char>(*s);
    if (c == '"' || c == '\\') {
      std::fputc('\\', f);
      std::fputc(c, f);
    } else if (c < 0x20) {
      std::fprintf(f, "\\u%04x", c);
    } else {
      std::fputc(c, f);
    }
  }
}

void WriteName(std::FILE* f, const PhaseRecord& p) {
  if (p.label[0] != '\0')
    WriteEscaped(f, p.label);
  else
    std::fprintf(f, "phase %d", p.index_in_step);
}

// ns on the recorder's clock -> µs with ns resolution.
double Us(std::int64_t ns) { return static_cast<double>(ns) * 1e-3; }

}  // namespace

ChromeTraceWriter::ChromeTraceWriter(const std::string& path, int pid) : path_(path), pid_(pid) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    InputProblem p;
    p.path = "--trace";
    p.message = std::string("cannot open the trace file for writing: ") + std::strerror(errno);
    p.file = path;
    throw InputError({p});
  }
  std::fputs("{\"traceEvents\":[", file_);
  tail_ = std::ftell(file_);
  NameRow(kPhaseTid, "phases (calling thread)", -2);
  NameRow(kStepTid, "steps", -3);
  BeginEvent();
  std::fprintf(file_, "{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":%d,\"tid\":0,\"args\":{\"name\":\"fpsflow\"}}",
               pid_);
  EndFlush();
}

ChromeTraceWriter::~ChromeTraceWriter() { Close(); }

void ChromeTraceWriter::BeginEvent() {
  std::fputs(first_ ? "\n" : ",\n", file_);
  first_ = false;
  ++events_;
}

// The document is closed after every flush; the next flush seeks back over "\n]}\n" (4 bytes,
// always shorter than the event that replaces it, so no stale byte survives).
void ChromeTraceWriter::EndFlush() {
  tail_ = std::ftell(file_);
  std::fputs("\n]}\n", file_);
  std::fflush(file_);
}

void ChromeTraceWriter::NameRow(int tid, const char* name, int sort_index) {
  BeginEvent();
  std::fprintf(file_, "{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":%d,\"tid\":%d,\"args\":{\"name\":\"", pid_, tid);
  WriteEscaped(file_, name);
  std::fputs("\"}}", file_);
  BeginEvent();
  std::fprintf(file_, "{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":%d,\"tid\":%d,\"args\":{\"sort_index\":%d}}",
               pid_, tid, sort_index);
}

void ChromeTraceWriter::Flush(const TaskRecorder& rec) {
  if (file_ == nullptr) return;
  std::fseek(file_, tail_, SEEK_SET);
  const std::int64_t first = std::max(next_phase_, rec.oldest_phase());
  lost_ += first - next_phase_;
  std::int64_t seq = first;
  for (; seq < rec.phases_started(); ++seq) {
    const PhaseRecord& p = *rec.phase(seq);
    if (p.state == PhaseState::kRunning) break;
    const std::span<const TaskEvent> ev = rec.events(seq);
    for (int i = 0; i < p.n; ++i) {
      const TaskEvent& e = ev[i];
      if (!e.done()) continue;  // its body threw
      if (e.slot >= 0 && e.slot < kMaxNamedSlots && !slot_named_[e.slot]) {
        slot_named_[e.slot] = true;
        char name[32];
        std::snprintf(name, sizeof name, "thread slot %d", e.slot);
        NameRow(e.slot, name, e.slot);
      }
      BeginEvent();
      std::fputs("{\"name\":\"", file_);
      WriteName(file_, p);
      std::fprintf(file_,
                   " %d\",\"cat\":\"task\",\"ph\":\"X\",\"ts\":%.3f,\"dur\":%.3f,\"pid\":%d,\"tid\":%d,"
                   "\"args\":{\"phase\":%lld,\"step\":%lld,\"index\":%d}}",
                   i, Us(e.start_ns), Us(e.duration_ns()), pid_, e.slot, static_cast<long long>(p.seq),
                   static_cast<long long>(p.step), i);
    }
    BeginEvent();
    std::fputs("{\"name\":\"", file_);
    WriteName(file_, p);
    std::fprintf(file_,
                 "\",\"cat\":\"phase\",\"ph\":\"X\",\"ts\":%.3f,\"dur\":%.3f,\"pid\":%d,\"tid\":%d,"
                 "\"args\":{\"phase\":%lld,\"step\":%lld,\"n\":%d,\"failed\":%s}}",
                 Us(p.begin_ns), Us(p.end_ns - p.begin_ns), pid_, kPhaseTid, static_cast<long long>(p.seq),
                 static_cast<long long>(p.step), p.n, p.state == PhaseState::kFailed ? "true" : "false");
  }
  next_phase_ = seq;
  // Nested phases finished since the last flush (one that overran the ring is lost: counted with
  // the phases), up to the first still running or belonging to an outer phase not yet written.
  const std::int64_t first_nested = std::max(next_nested_, rec.oldest_nested());
  lost_ += first_nested - next_nested_;
  std::int64_t q = first_nested;
  for (; q < rec.nested_started(); ++q) {
    const NestedPhaseRecord& np = *rec.nested_phase(q);
    if (np.state == PhaseState::kRunning || np.outer_phase >= next_phase_) break;
    const std::span<const TaskEvent> ev = rec.nested_events(q);
    for (int i = 0; i < np.n; ++i) {
      const TaskEvent& e = ev[i];
      if (!e.done()) continue;
      BeginEvent();
      std::fprintf(file_,
                   "{\"name\":\"nested %d\",\"cat\":\"nested\",\"ph\":\"X\",\"ts\":%.3f,\"dur\":%.3f,\"pid\":%d,"
                   "\"tid\":%d,\"args\":{\"outer_phase\":%lld,\"nested\":%lld,\"index\":%d}}",
                   i, Us(e.start_ns), Us(e.duration_ns()), pid_, e.slot, static_cast<long long>(np.outer_phase),
                   static_cast<long long>(np.seq), i);
    }
  }
  next_nested_ = q;
  std::int64_t s = std::max(next_step_, rec.oldest_step());
  for (; s < rec.steps_started(); ++s) {
    const StepRecord& st = *rec.step(s);
    if (!st.done()) break;
    BeginEvent();
    std::fprintf(file_,
                 "{\"name\":\"step %lld\",\"cat\":\"step\",\"ph\":\"X\",\"ts\":%.3f,\"dur\":%.3f,\"pid\":%d,"
                 "\"tid\":%d,\"args\":{\"phases\":%lld}}",
                 static_cast<long long>(st.seq), Us(st.begin_ns), Us(st.end_ns - st.begin_ns), pid_, kStepTid,
                 static_cast<long long>(st.end_phase - st.first_phase));
  }
  next_step_ = s;
  EndFlush();
}

void ChromeTraceWriter::Close() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace fps::tasks
