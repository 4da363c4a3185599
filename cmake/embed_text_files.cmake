# Writes a C++ source defining `const std::vector<std::pair<std::string, std::string>>& FUNCTION()`: the
# {name, text} of each of FILES (a comma-separated list of paths), so a program needs no config folder at run
# time. Run as a script (cmake -P) from a custom command:
#   FILES     the files, in the order the function returns them
#   FUNCTION  the C++ function's name (in namespace fdvr)
#   NAMES     "file" (name with extension) or "stem" (without)
#   FROM      what the files are, for the generated file's header comment
#   OUT       the .cpp to write (rewritten only when its text changes)
set(body "// Generated from ${FROM} by cmake/embed_text_files.cmake. Do not edit.\n#include <string>\n#include <utility>\n#include <vector>\nnamespace fdvr {\nconst std::vector<std::pair<std::string, std::string>>& ${FUNCTION}() {\n  static const std::vector<std::pair<std::string, std::string>> files = {\n")
string(REPLACE "," ";" files "${FILES}")
foreach(f ${files})
  if(NAMES STREQUAL "stem")
    get_filename_component(name ${f} NAME_WE)
  else()
    get_filename_component(name ${f} NAME)
  endif()
  file(READ ${f} text)
  string(APPEND body "    {\"${name}\", R\"fdvrtext(${text})fdvrtext\"},\n")
endforeach()
string(APPEND body "  };\n  return files;\n}\n}  // namespace fdvr\n")
file(WRITE ${OUT}.tmp "${body}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
