#include "engine/hull/wamit_files.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "engine/core/error.h"

namespace fps::engine {

namespace {

// A broken 9000-line file would otherwise print 9000 problems; the rest are counted.
constexpr std::size_t kMaxReportedProblems = 100;

// Headings are compared after shifting by 360°; the slack absorbs the 7-digit printing of BETA.
constexpr double kHeadingSlack_deg = 1e-6;

// Relative slack on the highest frequency before a frequency counts as "above the table".
constexpr double kOmegaSlack = 1e-12;

class ProblemList {
 public:
  explicit ProblemList(std::string file) : file_(std::move(file)) {}

  void Add(int line, const std::string& message) {
    ++count_;
    if (problems_.size() < kMaxReportedProblems) problems_.push_back({"row", message, file_, line});
  }

  void ThrowIfAny() {
    if (count_ == 0) return;
    if (count_ > problems_.size()) {
      std::ostringstream os;
      os << count_ - problems_.size() << " further problem(s) not listed";
      problems_.push_back({"", os.str(), file_, 0});
    }
    throw InputError(std::move(problems_));
  }

 private:
  std::string file_;
  std::vector<InputProblem> problems_;
  std::size_t count_ = 0;
};

struct TextRow {
  int line = 0;
  std::vector<std::string> tokens;
};

[[noreturn]] void ThrowCannotOpen(const std::string& path) {
  throw InputError({InputProblem{"", "cannot open the file for reading", path, 0}});
}

std::vector<std::string> SplitWhitespace(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  std::string tok;
  while (is >> tok) out.push_back(tok);
  return out;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Non-blank lines of a whitespace-separated WAMIT file, with their 1-based line numbers. One
// leading header line whose first token starts with "WAMIT" is skipped.
std::vector<TextRow> ReadWhitespaceRows(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowCannotOpen(path);
  std::vector<TextRow> rows;
  std::string text;
  int line = 0;
  bool first = true;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();  // CRLF files (r-test)
    auto tokens = SplitWhitespace(text);
    if (tokens.empty()) continue;
    if (first && tokens[0].rfind("WAMIT", 0) == 0) {
      first = false;
      continue;
    }
    first = false;
    rows.push_back({line, std::move(tokens)});
  }
  return rows;
}

// Fortran may write D exponents (1.0D+03); strtod does not know them.
bool ParseReal(const std::string& tok, double& v) {
  std::string s = tok;
  for (char& ch : s)
    if (ch == 'D' || ch == 'd') ch = 'E';
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(v);
}

bool ParseInt(const std::string& tok, long& v) {
  char* end = nullptr;
  errno = 0;
  v = std::strtol(tok.c_str(), &end, 10);
  return end != tok.c_str() && *end == '\0' && errno != ERANGE;
}

// Column layout of one file type: names (for messages) and which columns are mode indices.
struct Layout {
  std::vector<std::string> names;
  std::vector<bool> is_index;
  std::string Describe(std::size_t n) const {
    std::string s;
    for (std::size_t c = 0; c < n && c < names.size(); ++c) s += (c ? " " : "") + names[c];
    return s;
  }
};

// Parses the first `n_parse` columns of a row whose column count must be one of `counts`; index
// columns must be integers 1..6. Reports every bad column. Returns false when the row is unusable.
bool ParseRow(const TextRow& row, const Layout& layout, std::initializer_list<std::size_t> counts,
              std::vector<double>& values, ProblemList& problems) {
  const std::size_t n = row.tokens.size();
  if (std::find(counts.begin(), counts.end(), n) == counts.end()) {
    std::ostringstream os;
    os << "expected ";
    std::size_t k = 0;
    for (std::size_t c : counts) os << (k++ ? " or " : "") << c;
    os << " columns (" << layout.Describe(*std::max_element(counts.begin(), counts.end()))
       << "), got " << n;
    problems.Add(row.line, os.str());
    return false;
  }
  values.assign(n, 0.0);
  bool ok = true;
  for (std::size_t c = 0; c < n; ++c) {
    const std::string& tok = row.tokens[c];
    if (layout.is_index[c]) {
      long i = 0;
      if (!ParseInt(tok, i) || i < 1 || i > 6) {
        std::ostringstream os;
        os << "column " << c + 1 << " (" << layout.names[c] << "): expected a mode index 1..6, got '"
           << tok << "'";
        problems.Add(row.line, os.str());
        ok = false;
      }
      values[c] = static_cast<double>(i);
    } else if (!ParseReal(tok, values[c])) {
      std::ostringstream os;
      os << "column " << c + 1 << " (" << layout.names[c] << "): expected a finite number, got '"
         << tok << "'";
      problems.Add(row.line, os.str());
      ok = false;
    }
  }
  return ok;
}

enum class PeriodKind { kFinite, kZeroFrequency, kInfiniteFrequency, kBad };

// PER = -1: ω = 0; PER = 0: ω = ∞; PER > 0: ω = 2π/PER; any other negative value is an error.
PeriodKind ClassifyPeriod(double per, int line, ProblemList& problems) {
  if (per > 0.0) return PeriodKind::kFinite;
  if (per == 0.0) return PeriodKind::kInfiniteFrequency;
  if (per == -1.0) return PeriodKind::kZeroFrequency;
  std::ostringstream os;
  os << "column 1 (PER): period " << per
     << " s is negative; the only negative value allowed is -1 (meaning ω = 0)";
  problems.Add(line, os.str());
  return PeriodKind::kBad;
}

std::string PeriodLabel(double per) {
  std::ostringstream os;
  if (per == -1.0)
    os << "PER = -1 (ω = 0)";
  else if (per == 0.0)
    os << "PER = 0 (ω = ∞)";
  else
    os << "PER = " << per << " s (ω = " << 2.0 * kPi / per << " rad/s)";
  return os.str();
}

// WAMIT length exponents (manual §4): number of rotational indices among the entry's indices.
int RotCount(int i) { return i >= 4 ? 1 : 0; }

void DemandScaling(const WamitScaling& s) {
  FPS_DEMAND(s.ulen_m > 0.0 && s.rho_kg_m3 > 0.0 && s.g_m_s2 > 0.0,
             "WamitScaling must be set: ulen=" << s.ulen_m << " rho=" << s.rho_kg_m3
                                               << " g=" << s.g_m_s2);
}

// ---- Per-mode grids keyed by period and heading (shared by .3 and .9) ---------------------------

struct ModeEntries {
  int first_line = 0;
  std::array<int, 6> line{};  // 0 = absent
  std::array<std::complex<double>, 6> value{};
};

// Finite periods sorted descending, i.e. ω ascending.
using HeadingMap = std::map<double, ModeEntries>;
using PeriodHeadingMap = std::map<double, HeadingMap, std::greater<double>>;

void StoreMode(HeadingMap& hm, double beta, int mode, std::complex<double> v, int line, double per,
               ProblemList& problems) {
  ModeEntries& e = hm[beta];
  if (e.first_line == 0) e.first_line = line;
  int& slot = e.line[mode - 1];
  if (slot != 0) {
    std::ostringstream os;
    os << "duplicated entry for " << PeriodLabel(per) << ", heading " << beta << " deg, mode "
       << mode << " (first given on line " << slot << ")";
    problems.Add(line, os.str());
    return;
  }
  slot = line;
  e.value[mode - 1] = v;
}

// Checks that every (period, heading) has every mode used anywhere and every heading used anywhere.
// Returns the sorted heading union and the mode union.
void CheckModeGrid(const std::vector<std::pair<double, const HeadingMap*>>& groups,
                   std::vector<double>& headings, std::array<bool, 6>& modes,
                   ProblemList& problems) {
  modes.fill(false);
  std::map<double, bool> heading_set;
  for (const auto& [per, hm] : groups)
    for (const auto& [beta, e] : *hm) {
      heading_set[beta] = true;
      for (int m = 0; m < 6; ++m) modes[m] = modes[m] || e.line[m] != 0;
    }
  headings.clear();
  for (const auto& [beta, unused] : heading_set) headings.push_back(beta);
  for (const auto& [per, hm] : groups) {
    const int group_line = hm->empty() ? 0 : hm->begin()->second.first_line;
    for (double beta : headings) {
      const auto it = hm->find(beta);
      if (it == hm->end()) {
        std::ostringstream os;
        os << PeriodLabel(per) << ": no rows for heading " << beta
           << " deg, which other periods have (the grid must be complete)";
        problems.Add(group_line, os.str());
        continue;
      }
      for (int m = 0; m < 6; ++m)
        if (modes[m] && it->second.line[m] == 0) {
          std::ostringstream os;
          os << PeriodLabel(per) << ", heading " << beta << " deg: no entry for mode " << m + 1
             << ", which other rows of the file have (the grid must be complete)";
          problems.Add(it->second.first_line, os.str());
        }
    }
  }
}

// Linear-interpolation bracket of x in the ascending grid g (x inside [g.front(), g.back()]).
struct Bracket {
  std::size_t i0 = 0, i1 = 0;
  double w1 = 0.0;  // value = (1 - w1) v[i0] + w1 v[i1]
};

Bracket FindBracket(const std::vector<double>& g, double x) {
  if (g.size() == 1 || x <= g.front()) return {0, 0, 0.0};
  if (x >= g.back()) return {g.size() - 1, g.size() - 1, 0.0};
  const auto it = std::upper_bound(g.begin(), g.end(), x);
  const std::size_t i1 = static_cast<std::size_t>(it - g.begin());
  const std::size_t i0 = i1 - 1;
  return {i0, i1, (x - g[i0]) / (g[i1] - g[i0])};
}

// β shifted by whole turns into [lo, lo + 360°) (fmod is exact, so table headings map onto
// themselves bit for bit; a β a hair below lo, within the slack, maps to lo), then placed in
// [lo, hi] when it fits. A periodic table (hi - lo >= 360°) places every β.
std::optional<Bracket> HeadingBracket(const std::vector<double>& headings, double heading_deg) {
  FPS_DEMAND(!headings.empty(), "empty heading grid");
  const double lo = headings.front(), hi = headings.back();
  double r = std::fmod(heading_deg - lo, 360.0);
  if (r < 0.0) r += 360.0;
  if (r > 360.0 - kHeadingSlack_deg) r -= 360.0;
  const double b = lo + r;
  if (b > hi + kHeadingSlack_deg) return std::nullopt;
  return FindBracket(headings, std::clamp(b, lo, hi));
}

}  // namespace

// ---- .1 -----------------------------------------------------------------------------------------

RadiationTable ReadWamit1(const std::string& path, const WamitScaling& scaling) {
  DemandScaling(scaling);
  const auto rows = ReadWhitespaceRows(path);
  ProblemList problems(path);
  const Layout layout{{"PER", "I", "J", "Abar", "Bbar"}, {false, true, true, false, false}};

  struct Group {
    int first_line = 0;
    std::array<int, 36> line{};
    std::array<double, 36> a{}, b{};
  };
  std::map<double, Group, std::greater<double>> finite;  // PER descending = ω ascending
  Group zero, inf;
  std::vector<double> v;
  for (const TextRow& row : rows) {
    if (!ParseRow(row, layout, {4, 5}, v, problems)) continue;
    const PeriodKind kind = ClassifyPeriod(v[0], row.line, problems);
    if (kind == PeriodKind::kBad) continue;
    if (kind == PeriodKind::kFinite && v.size() != 5) {
      problems.Add(row.line, "expected 5 columns (PER I J Abar Bbar) at a finite period, got 4: "
                             "only the PER = -1 and PER = 0 rows may omit Bbar");
      continue;
    }
    Group& g = kind == PeriodKind::kFinite ? finite[v[0]]
               : kind == PeriodKind::kZeroFrequency ? zero : inf;
    if (g.first_line == 0) g.first_line = row.line;
    const int i = static_cast<int>(v[1]), j = static_cast<int>(v[2]);
    const int idx = (i - 1) * 6 + (j - 1);
    if (g.line[idx] != 0) {
      std::ostringstream os;
      os << "duplicated entry (" << i << ", " << j << ") for " << PeriodLabel(v[0])
         << " (first given on line " << g.line[idx] << ")";
      problems.Add(row.line, os.str());
      continue;
    }
    g.line[idx] = row.line;
    g.a[idx] = v[3];
    g.b[idx] = v.size() == 5 ? v[4] : 0.0;  // B(0) = B(∞) = 0
  }
  if (rows.empty()) problems.Add(0, "the file has no data rows");

  // Pattern of (i, j) pairs present anywhere; every period must have all of them.
  std::array<bool, 36> pattern{};
  auto add_pattern = [&](const Group& g) {
    for (int k = 0; k < 36; ++k) pattern[k] = pattern[k] || g.line[k] != 0;
  };
  for (const auto& [per, g] : finite) add_pattern(g);
  if (zero.first_line) add_pattern(zero);
  if (inf.first_line) add_pattern(inf);
  auto check_pattern = [&](double per, const Group& g) {
    for (int k = 0; k < 36; ++k)
      if (pattern[k] && g.line[k] == 0) {
        std::ostringstream os;
        os << PeriodLabel(per) << ": no entry for (" << k / 6 + 1 << ", " << k % 6 + 1
           << "), which other periods have (the grid must be complete)";
        problems.Add(g.first_line, os.str());
      }
  };
  for (const auto& [per, g] : finite) check_pattern(per, g);
  if (zero.first_line) check_pattern(-1.0, zero);
  if (inf.first_line) check_pattern(0.0, inf);
  problems.ThrowIfAny();

  // A_ij = ρ L^k Abar, B_ij = ρ ω L^k Bbar, k = 3 + number of rotational indices.
  Mat6 scale_a;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      scale_a(i, j) = scaling.rho_kg_m3 * std::pow(scaling.ulen_m, 3 + RotCount(i + 1) + RotCount(j + 1));
  auto to_mat = [&](const std::array<double, 36>& x, double factor) {
    Mat6 m;
    for (int k = 0; k < 36; ++k) m(k / 6, k % 6) = x[k] * scale_a(k / 6, k % 6) * factor;
    return m;
  };
  RadiationTable t;
  t.source = path;
  for (const auto& [per, g] : finite) {
    const double omega = 2.0 * kPi / per;
    t.omega_rad_s.push_back(omega);
    t.added_mass.push_back(to_mat(g.a, 1.0));
    t.damping.push_back(to_mat(g.b, omega));
  }
  if (zero.first_line) {
    t.has_zero_frequency = true;
    t.added_mass_zero = to_mat(zero.a, 1.0);
  }
  if (inf.first_line) {
    t.has_infinite_frequency = true;
    t.added_mass_infinite = to_mat(inf.a, 1.0);
  }
  return t;
}

// ---- .3 -----------------------------------------------------------------------------------------

ExcitationTable ReadWamit3(const std::string& path, const WamitScaling& scaling) {
  DemandScaling(scaling);
  const auto rows = ReadWhitespaceRows(path);
  ProblemList problems(path);
  const Layout layout{{"PER", "BETA", "I", "|X|", "phase", "Re", "Im"},
                      {false, false, true, false, false, false, false}};
  PeriodHeadingMap finite;
  HeadingMap zero, inf;
  std::vector<double> v;
  for (const TextRow& row : rows) {
    if (!ParseRow(row, layout, {7}, v, problems)) continue;
    const PeriodKind kind = ClassifyPeriod(v[0], row.line, problems);
    if (kind == PeriodKind::kBad) continue;
    HeadingMap& hm = kind == PeriodKind::kFinite ? finite[v[0]]
                     : kind == PeriodKind::kZeroFrequency ? zero : inf;
    StoreMode(hm, v[1], static_cast<int>(v[2]), {v[5], v[6]}, row.line, v[0], problems);
  }
  if (finite.empty()) problems.Add(0, "the file has no rows at a finite period");
  std::vector<std::pair<double, const HeadingMap*>> groups;
  for (const auto& [per, hm] : finite) groups.emplace_back(per, &hm);
  if (!zero.empty()) groups.emplace_back(-1.0, &zero);
  std::vector<double> headings;
  std::array<bool, 6> modes{};
  CheckModeGrid(groups, headings, modes, problems);
  problems.ThrowIfAny();

  // X_i = ρ g L^m (Re + i Im), m = 2 + (i >= 4).
  Vec6 scale;
  for (int i = 0; i < 6; ++i)
    scale(i) = scaling.rho_kg_m3 * scaling.g_m_s2 * std::pow(scaling.ulen_m, 2 + RotCount(i + 1));
  auto to_vec = [&](const ModeEntries& e) {
    CVec6 x;
    for (int i = 0; i < 6; ++i) x(i) = e.value[i] * scale(i);
    return x;
  };
  ExcitationTable t;
  t.source = path;
  t.heading_deg = headings;
  for (const auto& [per, hm] : finite) {
    t.omega_rad_s.push_back(2.0 * kPi / per);
    for (double beta : headings) t.x.push_back(to_vec(hm.at(beta)));
  }
  if (!zero.empty()) {
    t.has_zero_frequency = true;
    for (double beta : headings) t.x_zero.push_back(to_vec(zero.at(beta)));
  }
  return t;
}

// ---- .hst ---------------------------------------------------------------------------------------

Mat6 ReadWamitHst(const std::string& path, const WamitScaling& scaling) {
  DemandScaling(scaling);
  const auto rows = ReadWhitespaceRows(path);
  ProblemList problems(path);
  const Layout layout{{"I", "J", "Cbar"}, {true, true, false}};
  std::array<int, 36> line{};
  Mat6 c = Mat6::Zero();
  std::vector<double> v;
  for (const TextRow& row : rows) {
    if (!ParseRow(row, layout, {3}, v, problems)) continue;
    const int i = static_cast<int>(v[0]), j = static_cast<int>(v[1]);
    const int idx = (i - 1) * 6 + (j - 1);
    if (line[idx] != 0) {
      std::ostringstream os;
      os << "duplicated entry (" << i << ", " << j << ") (first given on line " << line[idx] << ")";
      problems.Add(row.line, os.str());
      continue;
    }
    line[idx] = row.line;
    // C_ij = ρ g L^k Cbar, k = 2 + number of rotational indices.
    c(i - 1, j - 1) = v[2] * scaling.rho_kg_m3 * scaling.g_m_s2 *
                      std::pow(scaling.ulen_m, 2 + RotCount(i) + RotCount(j));
  }
  if (rows.empty()) problems.Add(0, "the file has no data rows");
  problems.ThrowIfAny();
  return c;  // entries not listed are zero
}

// ---- .8 / .9 ------------------------------------------------------------------------------------

namespace {

MeanDriftTable BuildDriftTable(const std::string& path, const PeriodHeadingMap& finite,
                               const WamitScaling& scaling, ProblemList& problems) {
  if (finite.empty()) problems.Add(0, "the file has no usable rows");
  std::vector<std::pair<double, const HeadingMap*>> groups;
  for (const auto& [per, hm] : finite) groups.emplace_back(per, &hm);
  std::vector<double> headings;
  std::array<bool, 6> modes{};
  CheckModeGrid(groups, headings, modes, problems);
  problems.ThrowIfAny();
  // D_i = ρ g L^m Fbar, m = 1 + (i >= 4).
  Vec6 scale;
  for (int i = 0; i < 6; ++i)
    scale(i) = scaling.rho_kg_m3 * scaling.g_m_s2 * std::pow(scaling.ulen_m, 1 + RotCount(i + 1));
  MeanDriftTable t;
  t.source = path;
  t.heading_deg = headings;
  for (const auto& [per, hm] : finite) {
    t.omega_rad_s.push_back(2.0 * kPi / per);
    for (double beta : headings) {
      const ModeEntries& e = hm.at(beta);
      Vec6 d;
      for (int i = 0; i < 6; ++i) d(i) = e.value[i].real() * scale(i);
      t.d.push_back(d);
    }
  }
  return t;
}

}  // namespace

MeanDriftTable ReadWamitMeanDrift(const std::string& path, const WamitScaling& scaling) {
  DemandScaling(scaling);
  const auto rows = ReadWhitespaceRows(path);
  ProblemList problems(path);
  const Layout layout{{"PER", "BETA1", "BETA2", "I", "|F|", "phase", "Re", "Im"},
                      {false, false, false, true, false, false, false, false}};
  PeriodHeadingMap finite;
  int skipped = 0;
  std::vector<double> v;
  for (const TextRow& row : rows) {
    if (!ParseRow(row, layout, {8}, v, problems)) continue;
    const PeriodKind kind = ClassifyPeriod(v[0], row.line, problems);
    if (kind == PeriodKind::kBad) continue;
    if (kind != PeriodKind::kFinite) {
      problems.Add(row.line, "column 1 (PER): zero- or infinite-frequency rows (PER = -1 or 0) "
                             "are not meaningful for a mean drift; expected PER > 0");
      continue;
    }
    if (v[1] != v[2]) {
      ++skipped;  // bidirectional (cross-heading) term: not a unidirectional mean drift
      continue;
    }
    // Re is the drift (the mean of a real quadratic quantity); Im is round-off.
    StoreMode(finite[v[0]], v[1], static_cast<int>(v[3]), {v[6], v[7]}, row.line, v[0], problems);
  }
  MeanDriftTable t = BuildDriftTable(path, finite, scaling, problems);
  t.skipped_cross_heading_rows = skipped;
  return t;
}

MeanDriftTable ReadMeanDriftCsv(const std::string& path, const std::string& case_name,
                                const WamitScaling& scaling, bool drop_excluded) {
  DemandScaling(scaling);
  std::ifstream in(path);
  if (!in) ThrowCannotOpen(path);
  ProblemList problems(path);
  const std::array<std::string, 6> kModeColumns = {"Fx_bar", "Fy_bar", "Fz_bar",
                                                   "Mx_bar", "My_bar", "Mz_bar"};
  std::map<std::string, std::size_t> col;
  std::size_t n_cols = 0;
  PeriodHeadingMap finite;
  bool any_case_row = false;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    text = Trim(text);
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(text);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(Trim(cell));
    if (!text.empty() && text.back() == ',') cells.push_back("");
    if (n_cols == 0) {  // header
      n_cols = cells.size();
      for (std::size_t c = 0; c < cells.size(); ++c) col[cells[c]] = c;
      std::vector<std::string> required = {"case", "omega_rad_s", "beta_deg"};
      required.insert(required.end(), kModeColumns.begin(), kModeColumns.end());
      for (const auto& r : required)
        if (!col.count(r)) problems.Add(line, "header: required column '" + r + "' is missing");
      problems.ThrowIfAny();
      continue;
    }
    if (cells.size() != n_cols) {
      std::ostringstream os;
      os << "expected " << n_cols << " comma-separated columns as in the header, got " << cells.size();
      problems.Add(line, os.str());
      continue;
    }
    if (cells[col["case"]] != case_name) continue;
    any_case_row = true;
    auto number = [&](const std::string& name, double& x) {
      if (ParseReal(cells[col[name]], x)) return true;
      problems.Add(line, "column '" + name + "': expected a finite number, got '" + cells[col[name]] + "'");
      return false;
    };
    double omega = 0.0, beta = 0.0;
    bool ok = number("omega_rad_s", omega) && number("beta_deg", beta);
    if (ok && omega <= 0.0) {
      std::ostringstream os;
      os << "column 'omega_rad_s': expected > 0, got " << omega;
      problems.Add(line, os.str());
      ok = false;
    }
    if (drop_excluded && col.count("excluded_from_9")) {
      double flag = 0.0;
      if (!number("excluded_from_9", flag)) continue;
      if (flag != 0.0) continue;
    }
    std::array<double, 6> f{};
    for (int i = 0; i < 6; ++i) ok = number(kModeColumns[i], f[i]) && ok;
    if (!ok) continue;
    const double per = 2.0 * kPi / omega;
    HeadingMap& hm = finite[per];
    if (const auto it = hm.find(beta); it != hm.end()) {
      std::ostringstream os;
      os << "duplicated entry for ω = " << omega << " rad/s, heading " << beta
         << " deg (first given on line " << it->second.first_line << ")";
      problems.Add(line, os.str());
      continue;
    }
    for (int i = 0; i < 6; ++i) StoreMode(hm, beta, i + 1, {f[i], 0.0}, line, per, problems);
  }
  if (n_cols == 0) problems.Add(0, "the file has no header line");
  if (n_cols != 0 && !any_case_row) problems.Add(0, "no rows with case '" + case_name + "'");
  problems.ThrowIfAny();
  return BuildDriftTable(path, finite, scaling, problems);
}

// ---- Interpolation ------------------------------------------------------------------------------

std::optional<CVec6> LookupExcitation(const ExcitationTable& t, double omega, double heading_deg) {
  FPS_DEMAND(!t.omega_rad_s.empty() && omega >= 0.0, "omega=" << omega);
  const auto hb = HeadingBracket(t.heading_deg, heading_deg);
  if (!hb) return std::nullopt;
  auto at_heading = [&](auto&& value_at) -> CVec6 {
    return (1.0 - hb->w1) * value_at(hb->i0) + hb->w1 * value_at(hb->i1);
  };
  const auto& w = t.omega_rad_s;
  if (omega > w.back() * (1.0 + kOmegaSlack)) return CVec6::Zero();
  if (omega < w.front()) {
    const CVec6 x1 = at_heading([&](std::size_t ib) { return t.at(0, ib); });
    if (!t.has_zero_frequency) return x1;
    const CVec6 x0 = at_heading([&](std::size_t ib) { return t.x_zero[ib]; });
    const double s = omega / w.front();
    return (1.0 - s) * x0 + s * x1;
  }
  const Bracket fb = FindBracket(w, omega);
  const CVec6 a = at_heading([&](std::size_t ib) { return t.at(fb.i0, ib); });
  const CVec6 b = at_heading([&](std::size_t ib) { return t.at(fb.i1, ib); });
  return (1.0 - fb.w1) * a + fb.w1 * b;
}

std::optional<Vec6> LookupMeanDrift(const MeanDriftTable& t, double omega, double heading_deg) {
  FPS_DEMAND(!t.omega_rad_s.empty() && omega >= 0.0, "omega=" << omega);
  const auto hb = HeadingBracket(t.heading_deg, heading_deg);
  if (!hb) return std::nullopt;
  auto at_heading = [&](std::size_t iw) -> Vec6 {
    return (1.0 - hb->w1) * t.at(iw, hb->i0) + hb->w1 * t.at(iw, hb->i1);
  };
  const auto& w = t.omega_rad_s;
  if (omega < w.front()) return (omega / w.front()) * at_heading(0);
  const Bracket fb = FindBracket(w, omega);  // above the table: the last row
  return (1.0 - fb.w1) * at_heading(fb.i0) + fb.w1 * at_heading(fb.i1);
}

}  // namespace fps::engine
