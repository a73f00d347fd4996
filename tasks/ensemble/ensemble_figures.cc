// The figures of an ensemble (declared in ensemble_report.h): replicate maxima on Gumbel probability
// paper, and the ensemble means with their confidence intervals per channel.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tasks/ensemble/ensemble_report.h"
#include "tasks/report/channel_info.h"
#include "tasks/report/cli_helpers.h"
#include "tasks/report/svg_plot.h"

namespace fps::tasks {

namespace fs = std::filesystem;

namespace {

// Text for SVG: the XML specials escaped.
std::string Xml(const std::string& t) {
  std::string o;
  for (char c : t) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else o += c;
  }
  return o;
}

constexpr int kW = 860, kH = 480, kLeft = 80, kRight = 24, kTop = 48, kBottom = 64;

// A framed plot area with ticks on [x0, x1] × [y0, y1]; maps data to pixels.
class Frame {
 public:
  Frame(double x0, double x1, double y0, double y1) {
    if (!(y1 > y0)) y0 -= 1.0, y1 += 1.0;
    if (!(x1 > x0)) x0 -= 1.0, x1 += 1.0;
    const double ys = NiceStep(y0, y1, 8);
    y0_ = std::floor(y0 / ys) * ys, y1_ = std::ceil(y1 / ys) * ys;
    x0_ = x0, x1_ = x1;
  }
  double X(double x) const { return kLeft + (x - x0_) / (x1_ - x0_) * (kW - kLeft - kRight); }
  double Y(double y) const { return kH - kBottom - (y - y0_) / (y1_ - y0_) * (kH - kTop - kBottom); }
  // Frame, grid and tick labels; x ticks only when numeric_x.
  void Draw(std::ostringstream& o, const std::string& title, const std::string& xlabel, const std::string& ylabel,
            bool numeric_x) const {
    o << "<rect width=\"" << kW << "\" height=\"" << kH << "\" fill=\"white\"/>\n";
    o << "<text x=\"" << kLeft << "\" y=\"28\" font-size=\"16\" font-family=\"sans-serif\">" << Xml(title)
      << "</text>\n";
    const double ys = NiceStep(y0_, y1_, 8);
    for (double v : TicksWithStep(y0_, y1_, ys)) {
      o << "<line x1=\"" << kLeft << "\" x2=\"" << kW - kRight << "\" y1=\"" << Y(v) << "\" y2=\"" << Y(v)
        << "\" stroke=\"#ddd\"/>\n";
      o << "<text x=\"" << kLeft - 6 << "\" y=\"" << Y(v) + 4 << "\" font-size=\"12\" text-anchor=\"end\" "
        << "font-family=\"sans-serif\">" << FormatTick(v, ys) << "</text>\n";
    }
    if (numeric_x) {
      const double xs = NiceStep(x0_, x1_, 10);
      for (double v : TicksWithStep(x0_, x1_, xs)) {
        o << "<line x1=\"" << X(v) << "\" x2=\"" << X(v) << "\" y1=\"" << kTop << "\" y2=\"" << kH - kBottom
          << "\" stroke=\"#ddd\"/>\n";
        o << "<text x=\"" << X(v) << "\" y=\"" << kH - kBottom + 18 << "\" font-size=\"12\" text-anchor=\"middle\" "
          << "font-family=\"sans-serif\">" << FormatTick(v, xs) << "</text>\n";
      }
    }
    o << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << kW - kLeft - kRight << "\" height=\""
      << kH - kTop - kBottom << "\" fill=\"none\" stroke=\"black\"/>\n";
    o << "<text x=\"" << (kLeft + kW - kRight) / 2 << "\" y=\"" << kH - 16 << "\" font-size=\"13\" "
      << "text-anchor=\"middle\" font-family=\"sans-serif\">" << Xml(xlabel) << "</text>\n";
    o << "<text transform=\"translate(18," << (kTop + kH - kBottom) / 2 << ") rotate(-90)\" font-size=\"13\" "
      << "text-anchor=\"middle\" font-family=\"sans-serif\">" << Xml(ylabel) << "</text>\n";
  }
  double x0() const { return x0_; }
  double x1() const { return x1_; }

 private:
  double x0_, x1_, y0_, y1_;
};

void Legend(std::ostringstream& o, int i, const std::string& colour, const std::string& text, bool dashed = false) {
  const int y = kTop + 16 + 18 * i, x = kLeft + 12;
  o << "<line x1=\"" << x << "\" x2=\"" << x + 22 << "\" y1=\"" << y << "\" y2=\"" << y << "\" stroke=\"" << colour
    << "\" stroke-width=\"2\"" << (dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
  o << "<text x=\"" << x + 28 << "\" y=\"" << y + 4 << "\" font-size=\"12\" font-family=\"sans-serif\">"
    << Xml(text) << "</text>\n";
}

// Replicate maxima x_(i) (sorted) at Gumbel reduced variates y_i = −ln(−ln(i/(N+1))) (Weibull
// plotting positions): a Gumbel sample lies on the line x = μ + β y.
std::string MaximaFigure(const EnsembleResult& r, std::size_t c) {
  const auto& s = r.summary[c];
  const ChannelInfo info = DescribeChannel(s.name);
  std::vector<double> x;
  for (const auto& rep : r.replicates)
    if (rep.status == "completed" && std::isfinite(rep.stats[c].max)) x.push_back(info.scale * rep.stats[c].max);
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = -std::log(-std::log((i + 1.0) / (n + 1.0)));
  const double ylo = std::min(-1.5, y.front() - 0.3), yhi = std::max(3.0, y.back() + 0.3);
  engine::GumbelParams mle = s.max_fit->params, mom = engine::FitGumbelMoments(std::vector<double>(x.begin(), x.end()));
  mle.location *= info.scale, mle.scale *= info.scale;
  double lo = x.front(), hi = x.back();
  for (double v : {mle.location + mle.scale * ylo, mle.location + mle.scale * yhi}) lo = std::min(lo, v), hi = std::max(hi, v);
  const Frame f(ylo, yhi, lo, hi);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kW << "\" height=\"" << kH << "\">\n";
  char title[256];
  std::snprintf(title, sizeof title, "%s %s: maxima of %zu replicates, Gumbel fit (MPM %.4g %s)", info.object.c_str(),
                info.quantity.c_str(), x.size(), mle.location, info.unit.c_str());
  f.Draw(o, title, "Gumbel reduced variate -ln(-ln F)", "Replicate maximum, " + info.axis_label, true);
  auto line = [&](const engine::GumbelParams& g, const char* colour, bool dashed) {
    o << "<line x1=\"" << f.X(ylo) << "\" y1=\"" << f.Y(g.location + g.scale * ylo) << "\" x2=\"" << f.X(yhi)
      << "\" y2=\"" << f.Y(g.location + g.scale * yhi) << "\" stroke=\"" << colour << "\" stroke-width=\"2\""
      << (dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
  };
  line(mle, SeriesColour(1), false);
  line(mom, SeriesColour(2), true);
  for (std::size_t i = 0; i < x.size(); ++i)
    o << "<circle class=\"sample\" cx=\"" << f.X(y[i]) << "\" cy=\"" << f.Y(x[i]) << "\" r=\"4\" fill=\""
      << SeriesColour(0) << "\"/>\n";
  o << "<path d=\"M" << f.X(0.0) << "," << f.Y(mle.location) - 7 << " l7,7 l-7,7 l-7,-7 z\" fill=\"" << SeriesColour(3)
    << "\"/>\n";
  Legend(o, 0, SeriesColour(0), "replicate maxima (plotting position i/(N+1))");
  Legend(o, 1, SeriesColour(1), "Gumbel maximum likelihood");
  Legend(o, 2, SeriesColour(2), "Gumbel moments", true);
  Legend(o, 3, SeriesColour(3), "most probable maximum (mode, F = 1/e)");
  o << "</svg>\n";
  return o.str();
}

// Per key channel with this display unit: ensemble means of the replicates' mean, max and min with
// their intervals (error bars), and the most probable max/min.
std::string IntervalsFigure(const EnsembleResult& r, const std::vector<std::size_t>& cs, const std::string& unit,
                            const std::string& axis_label) {
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t c : cs) {
    const auto& s = r.summary[c];
    const double k = DescribeChannel(s.name).scale;
    for (const auto* a : {&s.mean, &s.max, &s.min})
      for (double v : {a->mean, a->interval.lo, a->interval.hi})
        if (std::isfinite(v)) lo = std::min(lo, k * v), hi = std::max(hi, k * v);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  hi += 0.4 * std::max(hi - lo, 1e-9);  // head room for the legend
  const Frame f(0.0, static_cast<double>(cs.size()), lo, hi);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kW << "\" height=\"" << kH << "\">\n";
  char title[200];
  std::snprintf(title, sizeof title, "Ensemble of %ld replicates: means with %g %% Student-t intervals (%s)",
                r.completed(), 100.0 * r.level, unit.c_str());
  f.Draw(o, title, "Channel", axis_label, false);
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const auto& s = r.summary[cs[i]];
    const ChannelInfo info = DescribeChannel(s.name);
    const double k = info.scale, xc = f.X(i + 0.5);
    int series = 0;
    for (const auto* a : {&s.mean, &s.max, &s.min}) {
      const double xs = xc + (series - 1) * 10.0;
      const char* col = SeriesColour(series++);
      if (!std::isfinite(a->mean)) continue;
      if (std::isfinite(a->interval.half_width))
        o << "<line class=\"interval\" x1=\"" << xs << "\" x2=\"" << xs << "\" y1=\"" << f.Y(k * a->interval.lo)
          << "\" y2=\"" << f.Y(k * a->interval.hi) << "\" stroke=\"" << col << "\" stroke-width=\"2\"/>\n";
      o << "<circle cx=\"" << xs << "\" cy=\"" << f.Y(k * a->mean) << "\" r=\"4\" fill=\"" << col << "\"/>\n";
    }
    for (double v : {s.most_probable_max, s.most_probable_min})
      if (std::isfinite(v))
        o << "<path d=\"M" << xc + 22 << "," << f.Y(k * v) - 5 << " l5,5 l-5,5 l-5,-5 z\" fill=\"" << SeriesColour(3)
          << "\"/>\n";
    o << "<text x=\"" << xc << "\" y=\"" << kH - kBottom + 18 << "\" font-size=\"11\" text-anchor=\"middle\" "
      << "font-family=\"sans-serif\">" << Xml(info.object + " " + info.quantity) << "</text>\n";
  }
  Legend(o, 0, SeriesColour(0), "mean");
  Legend(o, 1, SeriesColour(1), "max");
  Legend(o, 2, SeriesColour(2), "min");
  Legend(o, 3, SeriesColour(3), "most probable max / min (Gumbel)");
  o << "</svg>\n";
  return o.str();
}

}  // namespace

std::vector<std::string> WriteEnsembleFigures(const std::string& dir, const EnsembleResult& r) {
  std::vector<std::pair<std::string, std::string>> figs;
  // Maxima: hull surge, heave, pitch, and the line with the largest ensemble-mean top tension.
  int loaded = -1;
  for (std::size_t c = 0; c < r.summary.size(); ++c) {
    const ChannelInfo info = DescribeChannel(r.summary[c].name);
    if (info.key && info.unit == "kN" &&
        (loaded < 0 || r.summary[c].mean.mean > r.summary[static_cast<std::size_t>(loaded)].mean.mean))
      loaded = static_cast<int>(c);
  }
  for (std::size_t c = 0; c < r.summary.size(); ++c) {
    const std::string& n = r.summary[c].name;
    const bool wanted = n == "hull.x_m" || n == "hull.z_m" || n == "hull.pitch_deg" || static_cast<int>(c) == loaded;
    if (!wanted || !r.summary[c].max_fit) continue;
    std::string stem = "maxima_" + n;
    std::replace(stem.begin(), stem.end(), '.', '_');
    figs.push_back({stem, MaximaFigure(r, c)});
  }
  for (const auto& [unit, label] : std::vector<std::pair<std::string, std::string>>{
           {"kN", "Top tension (kN)"}, {"m", "Hull translation (m)"}, {"deg", "Hull rotation (deg)"}}) {
    std::vector<std::size_t> cs;
    for (std::size_t c = 0; c < r.summary.size(); ++c) {
      const ChannelInfo info = DescribeChannel(r.summary[c].name);
      if (info.key && info.unit == unit) cs.push_back(c);
    }
    if (!cs.empty()) figs.push_back({"intervals_" + unit, IntervalsFigure(r, cs, unit, label)});
  }
  const std::string exe = FindOnPath("rsvg-convert");
  std::vector<std::string> stems;
  for (const auto& [stem, svg] : figs) {
    const fs::path p = fs::path(dir) / (stem + ".svg");
    {
      std::ofstream f(p, std::ios::binary);
      f << svg;
    }
    if (!exe.empty()) SvgToPng(exe, p.string(), (fs::path(dir) / (stem + ".png")).string());
    stems.push_back(stem);
  }
  return stems;
}

}  // namespace fps::tasks
