#pragma once
// The reduction points of condensed strong coupling when the lines of one system are split over
// several processes ("parts") and the hull's six DOFs are replicated on every part (issue 8).
//
// Each part runs its own StrongCoupling over the lines it holds plus the hull, and its own
// NewmarkIntegrator over those DOFs. Wherever the single-process StrongCoupling sums over lines,
//   the hull residual   Σ_i G_iᵀ R_i            (R_i the top reaction of line i, G_i its lever arm),
//   the line loads      F = Σ_i F_i, M = Σ_i r_i × F_i,
//   the reduced matrix  K_hh + Σ_i T_iᵀ S_i T_i,
//   the reduced rhs     b_h + Σ_i T_iᵀ g_i,
//   Newton's norms      ‖r‖₂² = Σ_i ‖r_i‖₂² + ‖r_h‖₂²,  max |r|,  max |Δx|,
// every part needs every line's term. StrongCoupling packs its lines' terms into a slot of `width`
// doubles per line and calls GatherLines, which hands every part every line's slot, written by the
// part that holds the line; every part then forms the sums itself IN LINE ORDER (i = 0, 1, ...), the
// order of the single-process loops. Copying doubles is exact, so the sums, the 6×6 solve and every
// Newton decision (convergence, line search, tangent reuse, step cuts) are bit for bit those of the
// single-process run, on every part, whatever the number of parts or the order a transport combines
// messages in.
//
// The default (StrongCoupling without a reduction) is one process holding every line; no slot is
// then packed or copied. Implementations: tasks/mpi/line_exchange.h (MPI_Allgatherv), and an
// in-process one over threads in tests/mpi_stc_test.cc. engine/ never sees MPI.
#include <vector>

namespace fps::engine {

class StcReduction {
 public:
  // The widest slot StrongCoupling gathers (the evaluation slot with the 6×6 block, 44 doubles,
  // plus room); implementations may size their buffers to num_lines() × kMaxWidth up front.
  static constexpr int kMaxWidth = 64;

  virtual ~StcReduction() = default;
  // Lines of the whole system (every part).
  virtual int num_lines() const = 0;
  // The system indices of the lines this part holds, increasing.
  virtual const std::vector<int>& local_lines() const = 0;
  // Collective: every part calls it at the same point of the computation with the same width
  // (1 <= width <= kMaxWidth). mine: width doubles per line of local_lines(), in that order; on
  // return all[i·width .. (i+1)·width) holds line i's slot as its part wrote it, for every line
  // i < num_lines(). No allocation (called every Newton iteration).
  virtual void GatherLines(const double* mine, int width, double* all) = 0;
};

}  // namespace fps::engine
