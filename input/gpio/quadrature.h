// Quadrature rotary encoder decoding (KY-040 / EC11 style) with the transition table from
// controls.md section 12. State s = (A << 1) | B after active-low inversion; every valid transition adds
// +-1 to an accumulator, an impossible one (both lines changed: a lost edge) clears it and resynchronises,
// and detents are emitted only when the encoder reaches its rest state. Contact bounce on one line gives
// +1/-1 pairs that cancel, so it neither adds nor loses detents.
#pragma once

#include <cstdint>

namespace fdvr {

struct QuadratureOptions {
  int transitions_per_detent = 4;  // 4 full-step (KY-040, most EC11), 2 half-step, 1 quarter-step
  int rest_state = 3;              // s at a detent for full-step parts with pull-ups (unconfirmed per part)
  bool invert = false;             // which direction is "clockwise" depends on the wiring
};

class QuadratureDecoder {
 public:
  explicit QuadratureDecoder(QuadratureOptions options = {}, int a = 1, int b = 1);

  // Sets the level of line A (line 0) or B (line 1) to what the edge event reports; returns detents
  // completed by this edge (-1, 0 or +1).
  int edge(int line, int level);
  // Both levels sampled at once (polling, or a re-read after a burst): the only way an impossible
  // transition (both lines changed: an edge was lost) can be seen; it is counted, nothing is emitted and
  // the decoder resynchronises on the new state.
  int sample(int a, int b);
  // Forgets the partial detent and takes (a, b) as the current state.
  void resync(int a, int b);

  std::uint64_t invalid_transitions() const { return invalid_; }
  int state() const { return state_; }

 private:
  QuadratureOptions options_;
  int a_, b_, state_;
  int accumulator_ = 0;
  std::uint64_t invalid_ = 0;
};

}  // namespace fdvr
