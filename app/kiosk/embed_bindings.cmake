# Writes a C++ source holding the shipped bindings files of the default kiosk (BINDINGS: a comma-separated list of paths), so a
# kiosk with no bindings configured knows every supported device without a config folder at run time.
set(body "// Generated from config/bindings by app/kiosk/embed_bindings.cmake. Do not edit.\n#include <string>\n#include <utility>\n#include <vector>\nnamespace fdvr {\nconst std::vector<std::pair<std::string, std::string>>& embedded_bindings() {\n  static const std::vector<std::pair<std::string, std::string>> b = {\n")
string(REPLACE "," ";" files "${BINDINGS}")
foreach(f ${files})
  get_filename_component(name ${f} NAME)
  file(READ ${f} text)
  string(APPEND body "    {\"${name}\", R\"fdvrbind(${text})fdvrbind\"},\n")
endforeach()
string(APPEND body "  };\n  return b;\n}\n}  // namespace fdvr\n")
file(WRITE ${OUT}.tmp "${body}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
