#pragma once
// A four-entry memo of a load that depends on time only (WaveExcitation, WaveDrift: sums over every
// wave component, with a cosine each). Classical RK4 asks for t, t + dt/2 twice and t + dt, and the
// next step starts at t + dt again, so two of every four stage evaluations repeat an earlier time
// exactly; strong coupling's Newton iterations ask for the same t_{n+1} every iteration. Weak
// coupling also asks ahead (HullLoadModel::Prefetch) for the next step's two new stage times while
// the lines run, so its RK4 finds all four in the memo: four entries hold this step's t + dt/2 and
// t + dt (the next step's t) and the next step's two. A hit returns the stored value of the same
// deterministic function: the same bits as recomputing it. Times are compared exactly (the stage
// times are computed the same way every time); entries are replaced oldest first. Not thread-safe,
// like the load models that own it (hull_types.h).
#include "engine/core/types.h"

namespace fps::engine {

class LoadCache {
 public:
  // f(t_s) for a callable Vec6 f(double), from the memo when t_s was one of the last two times.
  template <class F>
  const Vec6& Get(double t_s, F&& f) {
    for (Entry& e : entries_)
      if (e.valid && e.t_s == t_s) return e.load;
    Entry& e = entries_[next_];
    next_ = (next_ + 1) % kEntries;
    e.load = f(t_s);
    e.t_s = t_s;
    e.valid = true;
    return e.load;
  }

 private:
  struct Entry {
    double t_s = 0.0;
    Vec6 load = Vec6::Zero();
    bool valid = false;
  };
  static constexpr int kEntries = 4;
  Entry entries_[kEntries];
  int next_ = 0;
};

}  // namespace fps::engine
