#include "input/gpio/quadrature.h"

namespace fdvr {
namespace {
// Rows: previous state, columns: new state; 2 marks an invalid transition (both lines changed).
constexpr int kDelta[4][4] = {
    {0, +1, -1, 2},
    {-1, 0, 2, +1},
    {+1, 2, 0, -1},
    {2, -1, +1, 0},
};
}  // namespace

QuadratureDecoder::QuadratureDecoder(QuadratureOptions options, int a, int b)
    : options_(options), a_(a != 0), b_(b != 0), state_((a_ << 1) | b_) {
  if (options_.transitions_per_detent != 1 && options_.transitions_per_detent != 2) options_.transitions_per_detent = 4;
  options_.rest_state &= 3;
}

void QuadratureDecoder::resync(int a, int b) {
  a_ = a != 0;
  b_ = b != 0;
  state_ = (a_ << 1) | b_;
  accumulator_ = 0;
}

int QuadratureDecoder::edge(int line, int level) {
  return line == 0 ? sample(level, b_) : sample(a_, level);
}

int QuadratureDecoder::sample(int a, int b) {
  a_ = a != 0;
  b_ = b != 0;
  int s = (a_ << 1) | b_;
  int d = kDelta[state_][s];
  state_ = s;
  if (d == 2) {
    ++invalid_;
    accumulator_ = 0;
    return 0;
  }
  accumulator_ += d;
  int steps = options_.transitions_per_detent;
  int detent = 0;
  if (steps == 1) {
    detent = accumulator_;
    accumulator_ = 0;
  } else {
    // Half-step parts rest at both 00 and 11 (the rest state and its complement).
    bool at_rest = s == options_.rest_state || (steps == 2 && s == (3 - options_.rest_state));
    if (at_rest) {
      if (accumulator_ >= steps) detent = 1;
      else if (accumulator_ <= -steps) detent = -1;
      accumulator_ = 0;
    }
  }
  return options_.invert ? -detent : detent;
}

}  // namespace fdvr
