#pragma once
// Chrome-trace JSON of a recorded run (the `--trace FILE` output; open it in chrome://tracing or
// https://ui.perfetto.dev). Trace Event Format, JSON object form:
//   {"traceEvents":[
//   {"name":"wkc.lines 3","cat":"task","ph":"X","ts":1234.567,"dur":45.125,"pid":1,"tid":0,"args":{...}},
//   ...
//   ]}
// One complete ("ph":"X") event per task — name = phase label + " " + index, tid = the thread slot
// that ran it, ts/dur in µs (ns resolution) on the recorder's clock — plus one per phase (the ForEach
// call, on its own row "phases") and one per step (row "steps"), and "M" metadata naming the rows.
// Nested phases (TaskRecorder::Nested, docs/performance.md §33): one event per chunk, name "nested
// <k>" (k its index), "cat":"nested", on the row of the slot that ran it, args outer phase and
// nested seq; they nest inside the outer task that ran them, or sit beside it on the other slots.
//
// Streaming and what a cut run leaves: Flush() appends every phase and step the recorder finished
// since the last flush, then writes the closing "]}" and fflush()es; the next Flush() overwrites that
// closing bracket (the file is seekable). So after every completed Flush the file is a complete,
// valid JSON document holding everything flushed so far; a process killed between flushes (SIGKILL,
// a crash, Ctrl-C) leaves exactly that. Only a kill INSIDE a flush leaves a truncated tail; every
// event is one line, so it is repaired by cutting after the last line that ends in "}," or "}" and
// appending "]}". The TaskRecorder flushes to an attached writer before its ring overwrites a phase.
// No allocation per flush (fixed-size formatting into the FILE buffer).
#include <cstdint>
#include <cstdio>
#include <string>

namespace fps::tasks {

class TaskRecorder;

class ChromeTraceWriter {
 public:
  // Creates/truncates path and writes an empty, already valid trace. Throws InputError naming the
  // path when the file cannot be opened for writing.
  explicit ChromeTraceWriter(const std::string& path, int pid = 1);
  ~ChromeTraceWriter();  // Close()
  ChromeTraceWriter(const ChromeTraceWriter&) = delete;
  ChromeTraceWriter& operator=(const ChromeTraceWriter&) = delete;

  // Appends what `recorder` finished since the last flush (a phase still running is left for the
  // next one). Phases the ring overwrote before they could be written are counted in lost_phases().
  void Flush(const TaskRecorder& recorder);
  // Closes the file (the document is complete after every Flush anyway). Idempotent.
  void Close();

  const std::string& path() const { return path_; }
  std::int64_t next_phase() const { return next_phase_; }  // first phase not yet written
  std::int64_t next_step() const { return next_step_; }
  std::int64_t events_written() const { return events_; }
  std::int64_t lost_phases() const { return lost_; }

 private:
  void BeginEvent();
  void EndFlush();
  void NameRow(int tid, const char* name, int sort_index);

  std::string path_;
  int pid_;
  std::FILE* file_ = nullptr;
  long tail_ = 0;  // offset of the closing "]}" that the next flush overwrites
  bool first_ = true;
  std::int64_t next_phase_ = 0, next_step_ = 0, events_ = 0, lost_ = 0;
  std::int64_t next_nested_ = 0;  // first nested phase not yet written
  static constexpr int kMaxNamedSlots = 1024;
  bool slot_named_[kMaxNamedSlots] = {};
};

}  // namespace fps::tasks
