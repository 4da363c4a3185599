// Visualization method codes of the thesis's study (table 5.1): "<blur>/<chroma>", e.g. "FF/NCC",
// "TFBB+DoF/RFBO+". Blur: FF (full focus), TFBB, DoF, TFBB+DoF. Chroma: NCC (none), RFBO+ (gradient
// red-blue), RFBO (discrete red-blue), YFCO (discrete yellow-cyan). Any combination is allowed.
#pragma once

#include <string>
#include <vector>

namespace fdvr::study {

enum class Chroma { None, GradientRedBlue, DiscreteRedBlue, DiscreteYellowCyan };

struct MethodCode {
  bool tfbb = false;
  bool dof = false;
  Chroma chroma = Chroma::None;

  bool operator==(const MethodCode& o) const { return tfbb == o.tfbb && dof == o.dof && chroma == o.chroma; }
  bool operator!=(const MethodCode& o) const { return !(*this == o); }
};

// Parses a code; throws fdvr::InputError naming `where` (e.g. "study.toml: case 'c3' key 'method'") on
// anything else. Accepts "DoF+TFBB" as well as "TFBB+DoF"; case of letters matters, as in the thesis.
MethodCode parse_method_code(const std::string& text, const std::string& where);

// The canonical spelling: "FF/NCC", "TFBB/RFBO+", "TFBB+DoF/YFCO", "DoF/NCC".
std::string to_string(const MethodCode& m);

// The reference of every comparison: full focus, natural colours.
inline MethodCode reference_method() { return MethodCode{}; }

// The seven methods of the thesis, in its table order (reference first).
std::vector<MethodCode> thesis_methods();

}  // namespace fdvr::study
