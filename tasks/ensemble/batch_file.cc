#include "tasks/ensemble/batch_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "engine/io/scenario_loader.h"
#include "engine/io/yaml_reader.h"
#include "tasks/ensemble/replicate_job.h"

namespace fps::tasks {

namespace fs = std::filesystem;
using engine::MapReader;
using engine::Need;
using engine::ProblemSink;
using engine::Range;

namespace {

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

bool SafeName(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

// Reads seeds / first_seed (whole numbers >= 0) from a mapping.
void ReadSeeds(MapReader& m, long* seeds, long* first) {
  int v = 0;
  if (m.ReadInt("seeds", v, Need::kOptional, Range::AtLeast(0, ">= 0"))) *seeds = v;
  if (m.ReadInt("first_seed", v, Need::kOptional, Range::AtLeast(0, ">= 0"))) *first = v;
}

// The variations of c applied to c->scenario; problems under path (the case's) at line.
void ApplyVariations(BatchCase* c, ProblemSink& sink, const std::string& path, int line) {
  engine::Scenario& s = c->scenario;
  auto problem = [&](const std::string& key, const std::string& msg) {
    sink.Add({path + "." + key, msg, sink.file(), line});
  };
  auto& env = s.environment;
  if (c->duration_s) {
    s.analysis.duration_s = *c->duration_s;
      // As `fpsflow run --duration`: only the duration changes (a ramp longer than the run is allowed).
  }
  if (c->heading_deg) {
    if (env.spectra.empty() && env.waves.empty()) {
      problem("heading_deg", "the scenario " + c->scenario_file + " has no waves to turn");
    } else {
      const double ref = env.spectra.empty() ? env.waves[0].direction_deg : env.spectra[0].direction_deg;
      const double turn = *c->heading_deg - ref;
      for (auto& w : env.waves) w.direction_deg += turn;
      for (auto& sea : env.spectra) sea.direction_deg += turn;
    }
  }
  if (c->Hs_m || c->Tp_s) {
    const std::string key = c->Hs_m ? "Hs_m" : "Tp_s";
    if (c->sea_state >= static_cast<int>(env.spectra.size())) {
      problem(key, "the scenario " + c->scenario_file + " has " + std::to_string(env.spectra.size()) +
                       " sea state(s) in environment.waves.spectra; sea_state " + std::to_string(c->sea_state) +
                       " does not exist");
    } else if (env.spectra[c->sea_state].type == engine::SpectrumType::kTable) {
      problem(key, "sea state " + std::to_string(c->sea_state) + " is a table spectrum: it has no Hs_m / Tp_s");
    } else {
      if (c->Hs_m) env.spectra[c->sea_state].Hs_m = *c->Hs_m;
      if (c->Tp_s) env.spectra[c->sea_state].Tp_s = *c->Tp_s;
    }
  }
  if (c->current_speed_m_s) {
    if (env.current.empty() || env.current[0].speed_m_s <= 0.0) {
      problem("current_speed_m_s", "the scenario " + c->scenario_file +
                                       " has no current profile with a surface speed > 0 to scale");
    } else {
      const double k = *c->current_speed_m_s / env.current[0].speed_m_s;
      for (auto& r : env.current) r.speed_m_s *= k;
    }
  }
  if (!c->lines.empty()) {
    std::vector<std::string> known;
    for (const auto& l : s.lines) known.push_back(l.name);
    std::set<std::string> keep(c->lines.begin(), c->lines.end());
    bool ok = true;
    for (const auto& n : c->lines)
      if (std::find(known.begin(), known.end(), n) == known.end()) {
        std::string msg = "unknown line '" + n + "' in " + c->scenario_file;
        const std::string guess = engine::ClosestWord(n, known);
        if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
        problem("lines", msg);
        ok = false;
      }
    if (ok) {
      std::vector<engine::LineSpec> kept;
      for (const auto& l : s.lines)
        if (keep.count(l.name)) kept.push_back(l);
      s.lines = kept;
    }
  }
}

}  // namespace

std::string BatchCase::Variations() const {
  std::vector<std::string> v;
  if (heading_deg) v.push_back("heading_deg=" + Num(*heading_deg));
  if (Hs_m) v.push_back("Hs_m=" + Num(*Hs_m));
  if (Tp_s) v.push_back("Tp_s=" + Num(*Tp_s));
  if ((Hs_m || Tp_s) && sea_state != 0) v.push_back("sea_state=" + std::to_string(sea_state));
  if (current_speed_m_s) v.push_back("current_speed_m_s=" + Num(*current_speed_m_s));
  if (!lines.empty()) {
    std::string l;
    for (const auto& n : lines) l += (l.empty() ? "" : " ") + n;
    v.push_back("lines=" + l);
  }
  if (duration_s) v.push_back("duration_s=" + Num(*duration_s));
  if (v.empty()) return "as written";
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
  return out;
}

Batch LoadBatchText(const std::string& text, const std::string& file_name, const std::string& base_dir) {
  ProblemSink sink(file_name);
  Batch b;
  b.file = file_name;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError({{"", "YAML syntax error: " + e.msg, file_name, engine::LineOf(e.mark)}});
  }
  MapReader top(sink, root, "");
  b.name = fs::path(file_name).stem().string();
  top.ReadString("name", b.name);
  std::string default_scenario;
  top.ReadString("scenario", default_scenario);
  long seeds = 0, first = 0;
  ReadSeeds(top, &seeds, &first);
  std::optional<double> duration;
  double d = 0.0;
  if (top.ReadDouble("duration_s", d, Need::kOptional, Range::Positive())) duration = d;
  const YAML::Node cases = top.Child("cases", Need::kRequired);
  top.Finish();
  auto resolve = [&](const std::string& f) {
    return fs::path(f).is_absolute() || base_dir.empty() ? f : (fs::path(base_dir) / f).lexically_normal().string();
  };
  std::map<std::string, engine::Scenario> loaded;  // by resolved file
  std::set<std::string> names;
  if (cases.IsDefined() && engine::ExpectSequence(sink, cases, "cases")) {
    if (cases.size() == 0) sink.Add("cases", cases.Mark(), "must list at least one case");
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const std::string path = "cases[" + std::to_string(i) + "]";
      MapReader m(sink, cases[i], path);
      if (!m.ok()) continue;
      BatchCase c;
      c.source_line = engine::LineOf(cases[i].Mark());
      c.seeds = seeds, c.first_seed = first, c.duration_s = duration;
      if (m.ReadString("name", c.name, Need::kRequired)) {
        if (!SafeName(c.name))
          sink.Add(m.PathOf("name"), m.MarkOf("name"),
                   "must be a directory name (letters, digits, '_', '-', '.'), got '" + c.name + "'");
        else if (!names.insert(c.name).second)
          sink.Add(m.PathOf("name"), m.MarkOf("name"), "duplicate case name '" + c.name + "'");
      }
      std::string scen = default_scenario;
      m.ReadString("scenario", scen);
      if (m.ReadDouble("heading_deg", d)) c.heading_deg = d;
      if (m.ReadDouble("Hs_m", d, Need::kOptional, Range::Positive())) c.Hs_m = d;
      if (m.ReadDouble("Tp_s", d, Need::kOptional, Range::Positive())) c.Tp_s = d;
      m.ReadInt("sea_state", c.sea_state, Need::kOptional, Range::AtLeast(0, ">= 0"));
      if (m.ReadDouble("current_speed_m_s", d, Need::kOptional, Range::NonNegative())) c.current_speed_m_s = d;
      if (m.ReadDouble("duration_s", d, Need::kOptional, Range::Positive())) c.duration_s = d;
      ReadSeeds(m, &c.seeds, &c.first_seed);
      const YAML::Node lines = m.Child("lines");
      if (lines.IsDefined() && engine::ExpectSequence(sink, lines, m.PathOf("lines"))) {
        if (lines.size() == 0) sink.Add(m.PathOf("lines"), lines.Mark(), "must name at least one line");
        for (std::size_t k = 0; k < lines.size(); ++k) {
          if (!lines[k].IsScalar())
            sink.Add(m.PathOf("lines") + "[" + std::to_string(k) + "]", lines[k].Mark(),
                     "expected a line name, got " + engine::Describe(lines[k]));
          else
            c.lines.push_back(lines[k].Scalar());
        }
      }
      m.Finish();
      if (scen.empty()) {
        sink.Add({path + ".scenario", "required key missing (no scenario here nor at the top of the file)", file_name,
                  c.source_line});
        continue;
      }
      c.scenario_file = resolve(scen);
      auto it = loaded.find(c.scenario_file);
      if (it == loaded.end()) {
        try {
          it = loaded.emplace(c.scenario_file, engine::LoadScenarioFile(c.scenario_file)).first;
        } catch (const InputError& e) {
          // The scenario's own problems, each under this case's path.
          for (InputProblem p : e.problems()) {
            p.path = path + ".scenario" + (p.path.empty() ? "" : ": " + p.path);
            sink.Add(p);
          }
          continue;
        }
      }
      c.scenario = it->second;
      const std::size_t before = sink.problems().size();
      ApplyVariations(&c, sink, path, c.source_line);
      if (sink.problems().size() == before && c.seeds > 0 && !HasRandomInput(c.scenario))
        sink.Add({path + ".seeds", "the scenario " + c.scenario_file +
                                       " has no random input (sea states or wind gusts): its replicates would all be "
                                       "the same run",
                  file_name, c.source_line});
      b.cases.push_back(std::move(c));
    }
  }
  if (!sink.empty()) throw InputError(sink.problems());
  return b;
}

Batch LoadBatchFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError({InputProblem{"", fs::exists(path, ec) ? "not a regular file" : "file not found", path, 0}});
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return LoadBatchText(text.str(), path, fs::path(path).parent_path().string());
}

}  // namespace fps::tasks
