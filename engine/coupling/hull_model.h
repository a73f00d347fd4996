#pragma once
// The hull as both couplings see it: rigid-body properties plus an ordered list of load models
// (gravity, hydrostatics, Morison members, radiation, excitation, drift, wind...). Loads are summed in
// list order, so every schedule gets the same bits.
#include <memory>
#include <vector>

#include "engine/hull/hull_types.h"
#include "engine/hull/rigid_body.h"

namespace fps::engine {

class HullModel {
 public:
  explicit HullModel(const RigidBodyProperties& props) : props_(props) {}

  void AddModel(std::unique_ptr<HullLoadModel> m) { models_.push_back(std::move(m)); }
  int num_models() const { return static_cast<int>(models_.size()); }

  // Clears out, then adds every model's loads at state s.
  void Loads(const RigidBodyState& s, const LoadContext& ctx, HullLoads* out) {
    out->Clear();
    for (auto& m : models_) m->Add(s, ctx, *out);
  }
  void AcceptStep(const RigidBodyState& s, double t_s) {
    for (auto& m : models_) m->AcceptStep(s, t_s);
  }
  // AcceptStep in parts (HullLoadModel::BeginAccept): the models' parts numbered in list order.
  void BeginAccept(const RigidBodyState& s, double t_s) {
    for (auto& m : models_) m->BeginAccept(s, t_s);
  }
  int AcceptParts() const {
    int n = 0;
    for (const auto& m : models_) n += m->AcceptParts();
    return n;
  }
  void AcceptPart(int k) {
    for (auto& m : models_) {
      const int parts = m->AcceptParts();
      if (k < parts) {
        m->AcceptPart(k);
        return;
      }
      k -= parts;
    }
  }
  void EndAccept() {
    for (auto& m : models_) m->EndAccept();
  }
  // Every model's time-only part at t_s, ahead of an Add at t_s (HullLoadModel::Prefetch).
  void Prefetch(double t_s) {
    for (auto& m : models_) m->Prefetch(t_s);
  }
  // Model k's alone: different models' Prefetch may run concurrently (each touches only its own memo).
  void PrefetchModel(int k, double t_s) { models_[k]->Prefetch(t_s); }
  const RigidBodyProperties& properties() const { return props_; }
  RigidBodyProperties& mutable_properties() { return props_; }

 private:
  RigidBodyProperties props_;
  std::vector<std::unique_ptr<HullLoadModel>> models_;
};

}  // namespace fps::engine
