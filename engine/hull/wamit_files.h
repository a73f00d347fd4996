#pragma once
// Readers for WAMIT numeric output files (WAMIT v7 User Manual, ch. 4 "Output"), returning
// dimensional SI tables, plus the interpolation rules the hull load models use on them.
//
// Non-dimensionalisation undone here (L = ULEN, ρ, g are given by the caller in WamitScaling; there
// are NO defaults, because HAMS-made files use g = 9.80665 and WAMIT/OpenFAST ones usually 9.81):
//   .1   PER I J Abar [Bbar]      A_ij = ρ L^k Abar,  B_ij = ρ ω L^k Bbar,
//                                  k = 3 (i, j <= 3), 4 (one index >= 4), 5 (both >= 4)
//   .3   PER BETA I |X| ph Re Im  X_i = ρ g L^m (Re + i Im),  m = 2 (i <= 3), 3 (i >= 4),
//                                  per metre of wave amplitude, time factor e^{+iωt}
//   .hst I J Cbar                 C_ij = ρ g L^k Cbar,  k = 2, 3, 4 (0, 1, 2 indices >= 4)
//   .8/.9 PER B1 B2 I |F| ph Re Im  mean drift D_i = ρ g L^m Re,  m = 1 (i <= 3), 2 (i >= 4),
//                                  per metre² of wave amplitude (the mean drift is real)
// Conventions of the data (see tests/data/wamit/README.md): PER is the period in seconds,
// PER = -1 is ω = 0, PER = 0 is ω = ∞ (both carry added mass only in a .1 file); BETA is the
// direction the waves travel toward, degrees from +x; moments are about the WAMIT origin O; all
// components are in the global axes of the body's mean position.
//
// Validation: every row is checked (column count, numbers, mode indices 1..6, integer indices,
// negative periods other than the -1 sentinel, duplicated entries) and the grid must be complete:
// an (i, j) pair (.1) or mode i (.3/.9) that appears at one frequency/heading must appear at every
// one (pairs or modes absent everywhere are zero, as WAMIT omits them by symmetry), and every
// frequency must carry the same headings. All problems are collected as InputProblem{file, path =
// "row", line, message} and thrown as one InputError. Blank lines are skipped, and one leading text
// header line starting with "WAMIT" (the optional header of WAMIT v7 numeric files) is allowed.
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/types.h"

namespace fps::engine {

using CVec6 = Eigen::Matrix<std::complex<double>, 6, 1>;

// Scales WAMIT made the numbers non-dimensional with. All must be > 0 (FPS_DEMAND).
struct WamitScaling {
  double ulen_m = 0.0;      // WAMIT ULEN [m]
  double rho_kg_m3 = 0.0;   // water density used by the BEM run [kg/m³]
  double g_m_s2 = 0.0;      // gravity used by the BEM run [m/s²]
};

// Added mass and radiation damping about O (global axes at the mean position).
struct RadiationTable {
  std::string source;                // file the table was read from
  std::vector<double> omega_rad_s;   // finite frequencies, strictly ascending, > 0
  std::vector<Mat6> added_mass;      // A(ω_n) [kg, kg m, kg m²]
  std::vector<Mat6> damping;         // B(ω_n) [N s/m, N s, N m s]
  bool has_zero_frequency = false;   // a PER = -1 row was present
  Mat6 added_mass_zero = Mat6::Zero();      // A(0)
  bool has_infinite_frequency = false;      // a PER = 0 row was present
  Mat6 added_mass_infinite = Mat6::Zero();  // A(∞)
};

// First-order wave excitation per unit wave amplitude, about O, for a wave whose elevation at O is
// Re{e^{iωt}}: F(t) = Re{X e^{iωt}} [N/m, N m/m].
struct ExcitationTable {
  std::string source;
  std::vector<double> omega_rad_s;  // finite frequencies, strictly ascending, > 0
  std::vector<double> heading_deg;  // strictly ascending, as in the file (no wrapping)
  std::vector<CVec6> x;             // x[iw * heading_deg.size() + ib]
  bool has_zero_frequency = false;  // PER = -1 rows were present (one per heading)
  std::vector<CVec6> x_zero;        // X(ω = 0, β_b), empty unless has_zero_frequency
  // PER = 0 (ω = ∞) rows are accepted and not stored: above the highest finite frequency the
  // excitation is taken as zero anyway (see LookupExcitation).
  const CVec6& at(std::size_t iw, std::size_t ib) const { return x[iw * heading_deg.size() + ib]; }
};

// Mean (zero-frequency) second-order drift per unit wave amplitude squared, about O
// [N/m², N m/m²], for unidirectional waves of heading β (BETA1 = BETA2).
struct MeanDriftTable {
  std::string source;
  std::vector<double> omega_rad_s;  // strictly ascending, > 0
  std::vector<double> heading_deg;  // strictly ascending
  std::vector<Vec6> d;              // d[iw * heading_deg.size() + ib]
  int skipped_cross_heading_rows = 0;  // .8/.9 rows with BETA1 != BETA2 (bidirectional; not used)
  const Vec6& at(std::size_t iw, std::size_t ib) const { return d[iw * heading_deg.size() + ib]; }
};

RadiationTable ReadWamit1(const std::string& path, const WamitScaling& scaling);
ExcitationTable ReadWamit3(const std::string& path, const WamitScaling& scaling);
Mat6 ReadWamitHst(const std::string& path, const WamitScaling& scaling);
// WAMIT .8 (momentum) or .9 (pressure) mean drift; zero/infinite-frequency rows are rejected.
MeanDriftTable ReadWamitMeanDrift(const std::string& path, const WamitScaling& scaling);

// The mean-drift CSV of data/semisub-jacob2012 (semisub_jacob2012_meandrift.csv): '#' comment
// lines, then a header naming at least case, omega_rad_s, beta_deg and Fx_bar, Fy_bar, Fz_bar,
// Mx_bar, My_bar, Mz_bar (non-dimensional as in a .9 file, re-dimensionalised with `scaling`);
// optional column excluded_from_9. Only rows whose case equals case_name are used; with
// drop_excluded, rows flagged excluded_from_9 = 1 (irregular-frequency band) are dropped.
MeanDriftTable ReadMeanDriftCsv(const std::string& path, const std::string& case_name,
                                const WamitScaling& scaling, bool drop_excluded = true);

// ---- Interpolation rules shared by the load models ---------------------------------------------
// Heading: linear in β between table headings. β is first shifted by a multiple of 360° into the
// table's range [β_min, β_max]; a table is periodic when β_max - β_min >= 360° (e.g. -180..180),
// then every β has a place. nullopt when β cannot be placed (the caller reports an InputError).
// Complex values are interpolated linearly in Re and Im (not in modulus and phase).

// Excitation at (ω, β): linear in ω between rows; below the lowest row, linear towards the ω = 0
// row when the file has one, otherwise the lowest row held constant; above the highest row zero
// (a wave shorter than the table's shortest is assumed to excite nothing: the BEM run says
// nothing about it, and first-order excitation decays with ω).
std::optional<CVec6> LookupExcitation(const ExcitationTable& table, double omega_rad_s,
                                      double heading_deg);

// Mean drift at (ω, β): linear in ω between rows; below the lowest row linear towards D = 0 at
// ω = 0 (long waves pass a body without reflection: drift vanishes); above the highest row the
// highest row held constant (short-wave drift tends to a constant reflection limit, not to zero).
std::optional<Vec6> LookupMeanDrift(const MeanDriftTable& table, double omega_rad_s,
                                    double heading_deg);

}  // namespace fps::engine
