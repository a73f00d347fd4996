#include "tasks/cli/plot_command.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/io/json_writer.h"
#include "engine/stats/channel_statistics.h"
#include "engine/stats/difference_stats.h"
#include "tasks/report/channel_info.h"
#include "tasks/report/cli_helpers.h"
#include "tasks/report/svg_plot.h"
#include "tasks/report/timeseries_reader.h"

namespace fps::tasks {
namespace {

namespace fs = std::filesystem;
using engine::JsonWriter;

// The paper's detail window (Figs 11-13) and, for shorter runs, the share of the record shown.
constexpr double kPaperDetailFrom_s = 600.0, kPaperDetailTo_s = 1000.0;
constexpr double kDetailLastFraction = 0.4;
// Two output times closer than this (relative to max(1, |t|)) are the same time: the CSV prints 10
// significant digits, so equal times print equally and different ones differ by far more.
constexpr double kSameTimeTolerance = 1e-9;
// Means within this relative distance are a tie (symmetric lines differ by round-off, ~1e-15 of the
// mean; 1e-9 is far above that and far below any physical difference): the first such line wins.
constexpr double kTieTolerance = 1e-9;
// A std below this fraction of max(1, |mean|) (in the series' units: SI, angles in deg) is round-off,
// not a signal: no relative difference is formed with it (double precision state carries ~1e-16
// relative, long chains of updates ~1e-12).
constexpr double kNegligibleStd = 1e-9;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t c = std::min(s.find(',', start), s.size());
    out.push_back(s.substr(start, c - start));
    start = c + 1;
  }
  return out;
}

std::optional<std::string> ReadText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return std::nullopt;
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The value after the first "key": in a summary.json this program wrote (keys used here are unique
// in it). Not a JSON parser: only for reading back our own files.
std::optional<std::string> JsonStringAfter(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": \"";
  const auto at = json.find(k);
  if (at == std::string::npos) return std::nullopt;
  const auto end = json.find('"', at + k.size());
  if (end == std::string::npos) return std::nullopt;
  return json.substr(at + k.size(), end - at - k.size());
}
std::optional<double> JsonNumberAfter(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const auto at = json.find(k);
  if (at == std::string::npos) return std::nullopt;
  char* end = nullptr;
  const char* p = json.c_str() + at + k.size();
  const double v = std::strtod(p, &end);
  if (end == p || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct Options {
  std::vector<std::string> runs;
  std::string out;
  std::vector<std::string> channels, labels;
  std::optional<double> from, to;
};

// Returns an error message for the usage line, or "" when the arguments parse.
std::string ParseOptions(const std::vector<std::string>& args, bool allow_channels, Options* o) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    const bool takes_value = s == "--out" || s == "--from" || s == "--to" || s == "--labels" ||
                             (allow_channels && s == "--channels");
    if (takes_value) {
      if (i + 1 >= args.size()) return s + " needs a value";
      const std::string& v = args[++i];
      double d = 0.0;
      if (s == "--out") {
        o->out = v;
      } else if (s == "--labels") {
        o->labels = SplitCommas(v);
      } else if (s == "--channels") {
        o->channels = SplitCommas(v);
        for (const auto& c : o->channels)
          if (c.empty()) return "--channels: empty channel name in '" + v + "'";
      } else if (!ParseNumber(v, &d)) {
        return s + ": expected a number, got '" + v + "'";
      } else if (s == "--from") {
        o->from = d;
      } else {
        o->to = d;
      }
    } else if (!s.empty() && s[0] == '-') {
      return "unknown option '" + s + "'";
    } else {
      o->runs.push_back(s);
    }
  }
  if (o->out.empty()) return "--out DIR is required";
  if (o->from && o->to && *o->to <= *o->from)
    return "--to must be after --from, got --from " + Num(*o->from) + " --to " + Num(*o->to);
  return "";
}

// One run read back: its time series (the needed channels only, in display units) and summary.
struct Run {
  std::string dir, label;
  std::unique_ptr<TimeseriesReader> reader;
  std::string summary;  // summary.json text ("" when absent)
  std::vector<double> t;
  std::vector<std::vector<double>> y;  // per loaded channel, parallel to Figures' channel list
};

std::string CouplingLabel(const std::string& c) {
  if (c == "wkc") return "WkC";
  if (c == "stc-global") return "StC (global)";
  if (c == "stc-condensed") return "StC (condensed)";
  return "";
}

std::string DirName(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string n = p.filename().string();
  return n.empty() ? dir : n;
}

// Labels: --labels, else the runs' couplings when they tell the runs apart, else directory names.
std::vector<std::string> Labels(const std::vector<Run>& runs, const std::vector<std::string>& given) {
  if (!given.empty()) return given;
  std::vector<std::string> l;
  for (const Run& r : runs) l.push_back(CouplingLabel(JsonStringAfter(r.summary, "coupling").value_or("")));
  auto distinct = [](const std::vector<std::string>& v) {
    return std::set<std::string>(v.begin(), v.end()).size() == v.size() &&
           std::none_of(v.begin(), v.end(), [](const std::string& s) { return s.empty(); });
  };
  if (distinct(l)) return l;
  l.clear();
  for (const Run& r : runs) l.push_back(DirName(r.dir));
  if (distinct(l)) return l;
  l.clear();
  for (const Run& r : runs) l.push_back(r.dir);
  return l;
}

struct Figure {
  std::string name;   // file stem
  std::string title;
  int channel = 0;    // index into the loaded channel list
  bool whole = false;  // the whole record, else the window
};

std::string FileStem(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  return o;
}

// The hull's channel prefix ("hull" in "hull.x_m"), "" for a line-only run.
std::string HullPrefix(const TimeseriesReader& r) {
  for (const auto& c : r.columns()) {
    if (c.size() <= 4 || c.compare(c.size() - 4, 4, ".x_m") != 0) continue;
    const std::string p = c.substr(0, c.size() - 4);
    if (r.Find(p + ".z_m") >= 0 && r.Find(p + ".pitch_deg") >= 0) return p;
  }
  return "";
}

// The line with the largest mean top tension over the whole record of r ("" when none).
std::string MostLoadedLine(TimeseriesReader& r) {
  std::vector<int> cols;
  std::vector<char> want(r.columns().size(), 0);
  for (std::size_t c = 0; c < r.columns().size(); ++c) {
    const std::string& n = r.columns()[c];
    if (n.size() > 10 && n.compare(n.size() - 10, 10, ".tension_N") == 0) {
      cols.push_back(static_cast<int>(c));
      want[c] = 1;
    }
  }
  if (cols.empty()) return "";
  std::vector<engine::RunningStats> s(cols.size());
  std::vector<double> row;
  while (r.Next(&row, want))
    for (std::size_t k = 0; k < cols.size(); ++k) s[k].Add(row[cols[k]]);
  r.Rewind();
  std::size_t best = 0;
  for (std::size_t k = 1; k < cols.size(); ++k)
    if (s[k].mean() > s[best].mean() + kTieTolerance * std::abs(s[best].mean())) best = k;
  const std::string& n = r.columns()[cols[best]];
  return n.substr(0, n.size() - 10);
}

std::string FigureTitle(const std::string& channel, const std::string& hull) {
  const ChannelInfo info = DescribeChannel(channel);
  if (info.object.empty() || info.object == hull) return info.quantity;
  return info.quantity + " — " + info.object;
}

// Everything plot and compare have in common: the runs read back and the figures to draw.
struct Plan {
  std::vector<Run> runs;
  std::vector<std::string> channels;  // loaded channels
  std::vector<Figure> figures;
  double t_first = 0.0, t_last = 0.0;  // the records' union
  double from = 0.0, to = 0.0;         // the window of the non-whole figures
};

// Opens every run, decides the figures, checks every channel in every run, loads the data. Throws
// InputError with every problem found; writes nothing. same_channels (compare): every run must have
// the first run's set of channels.
Plan MakePlan(const Options& o, bool same_channels) {
  Plan plan;
  std::vector<InputProblem> problems;
  for (const auto& d : o.runs) {
    Run r;
    r.dir = d;
    try {
      r.reader = std::make_unique<TimeseriesReader>(d);
    } catch (const InputError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
      continue;
    }
    r.summary = ReadText(fs::path(d) / "summary.json").value_or("");
    plan.runs.push_back(std::move(r));
  }
  if (!o.labels.empty() && o.labels.size() != o.runs.size())
    problems.push_back({"--labels", std::to_string(o.labels.size()) + " label(s) for " + std::to_string(o.runs.size()) +
                                        " run(s)", "", 0});
  if (!problems.empty()) throw InputError(problems);
  if (same_channels) {
    const TimeseriesReader& a = *plan.runs[0].reader;
    const std::set<std::string> ca(a.columns().begin(), a.columns().end());
    for (std::size_t i = 1; i < plan.runs.size(); ++i) {
      const TimeseriesReader& b = *plan.runs[i].reader;
      const std::set<std::string> cb(b.columns().begin(), b.columns().end());
      for (const auto& c : a.columns())
        if (!cb.count(c))
          problems.push_back({"", "no channel '" + c + "', which " + a.path() + " has: the runs' channels differ",
                              b.path(), 1});
      for (const auto& c : b.columns())
        if (!ca.count(c))
          problems.push_back({"", "no channel '" + c + "', which " + b.path() + " has: the runs' channels differ",
                              a.path(), 1});
    }
    if (!problems.empty()) throw InputError(problems);
  }

  TimeseriesReader& first = *plan.runs[0].reader;
  const std::string hull = HullPrefix(first);
  if (!o.channels.empty()) {
    for (const auto& c : o.channels) {
      if (std::find(plan.channels.begin(), plan.channels.end(), c) != plan.channels.end()) continue;  // once each
      plan.channels.push_back(c);
      plan.figures.push_back({FileStem(c), FigureTitle(c, hull), static_cast<int>(plan.channels.size()) - 1,
                              !o.from && !o.to});
    }
  } else {
    const std::string line = MostLoadedLine(first);
    if (!hull.empty()) {
      plan.channels = {hull + ".x_m", hull + ".z_m", hull + ".pitch_deg"};
      plan.figures = {{"surge", "Surge", 0, true},
                      {"surge_detail", "Surge (detail)", 0, false},
                      {"heave_detail", "Heave (detail)", 1, false},
                      {"pitch_detail", "Pitch (detail)", 2, false}};
    }
    if (!line.empty()) {
      plan.channels.push_back(line + ".tension_N");
      const int c = static_cast<int>(plan.channels.size()) - 1;
      if (hull.empty()) plan.figures.push_back({FileStem("tension_" + line), "Top tension — " + line, c, true});
      plan.figures.push_back({FileStem("tension_" + line + "_detail"), "Top tension — " + line + " (detail)", c, false});
    }
    if (plan.figures.empty())
      problems.push_back({"", "no hull motions and no line tensions to plot; name channels with --channels",
                          first.path(), 1});
  }
  // Every channel in every run.
  for (const Run& r : plan.runs)
    for (const auto& c : plan.channels)
      if (r.reader->Find(c) < 0) {
        std::string known;
        for (std::size_t k = 1; k < r.reader->columns().size() && k <= 12; ++k)
          known += (k > 1 ? ", " : "") + r.reader->columns()[k];
        if (r.reader->columns().size() > 13) known += ", ...";
        problems.push_back({o.channels.empty() ? "" : "--channels",
                            "unknown channel '" + c + "'; the time series has: " + known, r.reader->path(), 1});
      }
  if (!problems.empty()) throw InputError(problems);

  // Load t and the channels (display units).
  plan.t_first = std::numeric_limits<double>::infinity();
  plan.t_last = -plan.t_first;
  for (Run& r : plan.runs) {
    std::vector<int> cols;
    std::vector<double> scale;
    std::vector<char> want(r.reader->columns().size(), 0);
    for (const auto& c : plan.channels) {
      cols.push_back(r.reader->Find(c));
      want[cols.back()] = 1;
      scale.push_back(DescribeChannel(c).scale);
    }
    r.y.assign(cols.size(), {});
    std::vector<double> row;
    while (r.reader->Next(&row, want)) {
      r.t.push_back(row[0]);
      for (std::size_t k = 0; k < cols.size(); ++k) r.y[k].push_back(scale[k] * row[cols[k]]);
    }
    r.reader->Rewind();
    if (r.t.size() < 2) {
      problems.push_back({"", "fewer than 2 samples: nothing to plot", r.reader->path(), 0});
      continue;
    }
    plan.t_first = std::min(plan.t_first, r.t.front());
    plan.t_last = std::max(plan.t_last, r.t.back());
  }
  if (!problems.empty()) throw InputError(problems);

  // The window of the detail figures.
  if (o.from || o.to) {
    plan.from = o.from.value_or(plan.t_first);
    plan.to = o.to.value_or(plan.t_last);
    if (plan.from >= plan.t_last)
      problems.push_back({"--from", "must be before the end of the records (t = " + Num(plan.t_last) + " s), got " +
                                        Num(plan.from), "", 0});
    if (plan.to <= plan.t_first)
      problems.push_back({"--to", "must be after the start of the records (t = " + Num(plan.t_first) + " s), got " +
                                      Num(plan.to), "", 0});
    if (plan.to <= plan.from && problems.empty())
      problems.push_back({"--to", "must be after --from " + Num(plan.from) + ", got " + Num(plan.to), "", 0});
    if (!problems.empty()) throw InputError(problems);
  } else if (plan.t_first <= kPaperDetailFrom_s && plan.t_last >= kPaperDetailTo_s) {
    plan.from = kPaperDetailFrom_s;
    plan.to = kPaperDetailTo_s;
  } else {
    plan.from = plan.t_last - kDetailLastFraction * (plan.t_last - plan.t_first);
    plan.to = plan.t_last;
  }
  const std::vector<std::string> labels = Labels(plan.runs, o.labels);
  for (std::size_t i = 0; i < plan.runs.size(); ++i) plan.runs[i].label = labels[i];
  return plan;
}

// Renders every figure of the plan into out_dir (created here); returns 0, or 1 when a PNG
// conversion failed (the SVGs are written either way).
int WriteFigures(const Plan& plan, const std::string& out_dir, const char* command) {
  std::vector<std::pair<std::string, std::string>> svgs;  // stem, document
  for (const Figure& f : plan.figures) {
    PlotSpec spec;
    spec.title = f.title;
    spec.y_label = DescribeChannel(plan.channels[f.channel]).axis_label;
    spec.t_min = f.whole ? plan.t_first : plan.from;
    spec.t_max = f.whole ? plan.t_last : plan.to;
    std::vector<PlotSeries> series;
    for (const Run& r : plan.runs) series.push_back({r.label, r.t, r.y[f.channel]});
    svgs.emplace_back(f.name, RenderSvg(spec, series));
  }
  fs::create_directories(out_dir);
  for (const auto& [stem, doc] : svgs) WriteFileAtomically(fs::path(out_dir) / (stem + ".svg"), doc);
  const std::string exe = FindOnPath("rsvg-convert");
  int rc = 0;
  if (exe.empty()) {
    std::fprintf(stderr,
                 "fpsflow %s: rsvg-convert not found on PATH (Debian package librsvg2-bin): PNGs skipped, SVGs "
                 "written\n",
                 command);
  } else {
    for (const auto& [stem, doc] : svgs) {
      const std::string svg = (fs::path(out_dir) / (stem + ".svg")).string();
      const std::string png = (fs::path(out_dir) / (stem + ".png")).string();
      const int status = SvgToPng(exe, svg, png);
      if (status != 0) {
        std::fprintf(stderr, "fpsflow %s: %s failed on %s (status %d)\n", command, exe.c_str(), svg.c_str(), status);
        rc = 1;
      }
    }
  }
  std::printf("%zu figure(s) in %s:", svgs.size(), out_dir.c_str());
  for (const auto& [stem, doc] : svgs) std::printf(" %s.svg%s", stem.c_str(), exe.empty() ? "" : "/.png");
  std::printf("\n");
  std::printf("Runs:");
  for (std::size_t i = 0; i < plan.runs.size(); ++i)
    std::printf("%s %s = %s", i ? ";" : "", plan.runs[i].label.c_str(), plan.runs[i].dir.c_str());
  std::printf("; detail window %g to %g s\n", plan.from, plan.to);
  return rc;
}

int Usage(const char* command, const std::string& msg) {
  std::fprintf(stderr, "fpsflow %s: %s\nRun 'fpsflow --help' for usage.\n", command, msg.c_str());
  return kExitInvalidInput;
}

template <typename F>
int Guard(const char* command, F&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "fpsflow %s: %s\n", command, e.what());
    return kExitInvalidInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fpsflow %s: error: %s\n", command, e.what());
    return 1;
  }
}

// The RMS difference of every channel of A against B over [from, to] ∩ both records, streamed: B is
// read alongside A and linearly interpolated at A's output times (exact when the times agree).
struct ChannelDifference {
  std::string name;
  engine::DifferenceStats d;
};
struct Comparison {
  double from = 0.0, to = 0.0;
  bool window_from_summary = false;
  long samples = 0;
  bool interpolated = false;
  std::vector<ChannelDifference> channels;
};

Comparison CompareRuns(TimeseriesReader& a, TimeseriesReader& b, double from, double to) {
  Comparison cmp;
  cmp.from = from;
  cmp.to = to;
  const std::size_t n = a.columns().size();
  std::vector<int> in_b(n, -1);
  for (std::size_t c = 1; c < n; ++c) {
    in_b[c] = b.Find(a.columns()[c]);
    cmp.channels.push_back({a.columns()[c], {}});
  }
  std::vector<double> ra, b0, b1;
  bool have0 = false, have1 = b.Next(&b1);
  const engine::StatsWindow window{from, to};
  while (a.Next(&ra)) {
    const double t = ra[0];
    if (!window.Contains(t)) continue;
    // Advance B until b1 is the first row at or after t; b0 the row before it.
    while (have1 && b1[0] < t && std::abs(b1[0] - t) > kSameTimeTolerance * std::max(1.0, std::abs(t))) {
      b0.swap(b1);
      have0 = true;
      have1 = b.Next(&b1);
    }
    if (!have1) break;  // past B's end
    const bool same = std::abs(b1[0] - t) <= kSameTimeTolerance * std::max(1.0, std::abs(t));
    if (!same && !have0) continue;  // before B's start
    // b(t) = b0 + (b1 - b0)(t - t0)/(t1 - t0), or b1 itself at equal times.
    const double w = same ? 1.0 : (t - b0[0]) / (b1[0] - b0[0]);
    if (!same) cmp.interpolated = true;
    for (std::size_t c = 1; c < n; ++c) {
      const double vb = same ? b1[in_b[c]] : b0[in_b[c]] + (b1[in_b[c]] - b0[in_b[c]]) * w;
      cmp.channels[c - 1].d.Add(t, ra[c], vb);
    }
    ++cmp.samples;
  }
  a.Rewind();
  b.Rewind();
  return cmp;
}

}  // namespace

int PlotMain(const std::vector<std::string>& args) {
  Options o;
  const std::string err = ParseOptions(args, true, &o);
  if (!err.empty()) return Usage("plot", err);
  if (o.runs.empty()) return Usage("plot", "no RUN_DIR given");
  return Guard("plot", [&] {
    const Plan plan = MakePlan(o, false);
    return WriteFigures(plan, o.out, "plot");
  });
}

int CompareMain(const std::vector<std::string>& args) {
  Options o;
  const std::string err = ParseOptions(args, false, &o);
  if (!err.empty()) return Usage("compare", err);
  if (o.runs.size() != 2) return Usage("compare", "takes exactly two run directories, got " + std::to_string(o.runs.size()));
  return Guard("compare", [&] {
    Plan plan = MakePlan(o, true);
    TimeseriesReader& a = *plan.runs[0].reader;
    TimeseriesReader& b = *plan.runs[1].reader;

    // The window: --from/--to, else RUN_A's statistics window; clipped to what both records cover.
    const Run& ra = plan.runs[0];
    const Run& rb = plan.runs[1];
    const double lo = std::max(ra.t.front(), rb.t.front()), hi = std::min(ra.t.back(), rb.t.back());
    double from = lo, to = hi;
    bool from_summary = false;
    if (o.from || o.to) {
      from = std::max(lo, o.from.value_or(lo));
      to = std::min(hi, o.to.value_or(hi));
    } else if (const auto f = JsonNumberAfter(ra.summary, "window_from_s")) {
      const auto t = JsonNumberAfter(ra.summary, "window_to_s");
      from = std::max(lo, *f);
      to = std::min(hi, t.value_or(hi));
      from_summary = true;
    }
    if (!(to > from))
      throw InputError({{o.from || o.to ? "--from/--to" : "",
                         "the window " + Num(o.from.value_or(from)) + " to " + Num(o.to.value_or(to)) +
                             " s does not overlap the time both runs cover, " + Num(lo) + " to " + Num(hi) + " s",
                         b.path(), 0}});
    Comparison cmp = CompareRuns(a, b, from, to);
    cmp.window_from_summary = from_summary;
    if (cmp.samples == 0)
      throw InputError({{"", "no output time of " + a.path() + " falls in the window " + Num(from) + " to " + Num(to) +
                                 " s", b.path(), 0}});

    JsonWriter j;
    j.BeginObject();
    j.Key("run_a").BeginObject().Field("dir", ra.dir).Field("label", ra.label).EndObject();
    j.Key("run_b").BeginObject().Field("dir", rb.dir).Field("label", rb.label).EndObject();
    j.Field("window_from_s", cmp.from).Field("window_to_s", cmp.to);
    j.Field("window_source", o.from || o.to ? "--from/--to" : from_summary ? "run_a statistics window" : "common record");
    j.Field("samples", cmp.samples).Field("b_interpolated", cmp.interpolated);
    j.Key("definitions").BeginObject();
    j.Field("rms_difference", "sqrt(mean over run_a's output times in the window of (a - b)^2), in the time "
                              "series' units (SI, angles in deg); b linearly interpolated at run_a's times when "
                              "they differ");
    j.Field("max_abs_difference", "largest |a - b| at those times, at time_of_max_abs_difference_s");
    j.Field("relative_rms_difference", "rms_difference / std_a (null when std_a is round-off: <= 1e-9 max(1, |mean_a|))");
    j.EndObject();
    j.Key("channels").BeginObject();
    auto relative = [](const engine::DifferenceStats& d) {
      const double std_a = d.a().stddev();
      return std_a > kNegligibleStd * std::max(1.0, std::abs(d.a().mean())) ? d.rms() / std_a : std::nan("");
    };
    for (const auto& c : cmp.channels) {
      const double std_a = c.d.a().stddev();
      j.Key(c.name).BeginObject();
      j.Field("rms_difference", c.d.rms()).Field("max_abs_difference", c.d.max_abs());
      j.Field("time_of_max_abs_difference_s", c.d.time_of_max_abs());
      j.Field("mean_a", c.d.a().mean()).Field("std_a", std_a);
      j.Field("relative_rms_difference", relative(c.d));
      j.EndObject();
    }
    j.EndObject();
    j.EndObject();

    const int rc = WriteFigures(plan, o.out, "compare");
    WriteFileAtomically(fs::path(o.out) / "compare.json", j.str() + "\n");

    std::printf("Difference %s − %s from t = %g to %g s (%ld samples%s; every channel in %s):\n", ra.label.c_str(),
                rb.label.c_str(), cmp.from, cmp.to, cmp.samples, cmp.interpolated ? ", B interpolated" : "",
                (fs::path(o.out) / "compare.json").string().c_str());
    std::size_t width = 7;
    for (const auto& c : cmp.channels)
      if (DescribeChannel(c.name).key) width = std::max(width, c.name.size());
    const int w = static_cast<int>(width);
    std::printf("  %-*s %-4s %12s %12s %12s %10s\n", w, "channel", "unit", "RMS diff", "max |diff|", "std A",
                "RMS/std A");
    for (const auto& c : cmp.channels) {
      const ChannelInfo info = DescribeChannel(c.name);
      if (!info.key) continue;
      const double k = info.scale, rel = relative(c.d);
      char rel_s[32] = "-";
      if (std::isfinite(rel)) std::snprintf(rel_s, sizeof rel_s, "%.3g", rel);
      std::printf("  %-*s %-4s %12.4g %12.4g %12.4g %10s\n", w, c.name.c_str(), info.unit.c_str(), k * c.d.rms(),
                  k * c.d.max_abs(), k * c.d.a().stddev(), rel_s);
    }
    return rc;
  });
}

}  // namespace fps::tasks
