#include "app/study/method_code.h"

#include "platform/error.h"

namespace fdvr::study {

MethodCode parse_method_code(const std::string& text, const std::string& where) {
  auto fail = [&](const std::string& why) {
    throw InputError(where + ": method code '" + text + "' " + why +
                     " (expected <FF|TFBB|DoF|TFBB+DoF>/<NCC|RFBO+|RFBO|YFCO>, e.g. TFBB+DoF/RFBO+)");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos || text.find('/', slash + 1) != std::string::npos) fail("needs one '/'");
  const std::string blur = text.substr(0, slash), chroma = text.substr(slash + 1);
  MethodCode m;
  if (blur == "FF") {
  } else if (blur == "TFBB") {
    m.tfbb = true;
  } else if (blur == "DoF") {
    m.dof = true;
  } else if (blur == "TFBB+DoF" || blur == "DoF+TFBB") {
    m.tfbb = m.dof = true;
  } else {
    fail("has an unknown blur part '" + blur + "'");
  }
  if (chroma == "NCC") m.chroma = Chroma::None;
  else if (chroma == "RFBO+") m.chroma = Chroma::GradientRedBlue;
  else if (chroma == "RFBO") m.chroma = Chroma::DiscreteRedBlue;
  else if (chroma == "YFCO") m.chroma = Chroma::DiscreteYellowCyan;
  else fail("has an unknown chroma part '" + chroma + "'");
  return m;
}

std::string to_string(const MethodCode& m) {
  std::string blur = m.tfbb && m.dof ? "TFBB+DoF" : m.tfbb ? "TFBB" : m.dof ? "DoF" : "FF";
  const char* chroma = "NCC";
  switch (m.chroma) {
    case Chroma::None: chroma = "NCC"; break;
    case Chroma::GradientRedBlue: chroma = "RFBO+"; break;
    case Chroma::DiscreteRedBlue: chroma = "RFBO"; break;
    case Chroma::DiscreteYellowCyan: chroma = "YFCO"; break;
  }
  return blur + "/" + chroma;
}

std::vector<MethodCode> thesis_methods() {
  std::vector<MethodCode> out;
  for (const char* code : {"FF/NCC", "TFBB/NCC", "TFBB/RFBO+", "TFBB/YFCO", "TFBB+DoF/NCC", "TFBB+DoF/RFBO+",
                           "TFBB+DoF/YFCO"})
    out.push_back(parse_method_code(code, "built-in"));
  return out;
}

}  // namespace fdvr::study
