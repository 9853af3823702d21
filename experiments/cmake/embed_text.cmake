# Generates a C++ source defining `const std::string& NAME()` (namespace mforge::experiments) that
# returns the text of one file, so `mforge experiment` runs without the source tree.
# Invoked as `cmake -P` with -DIN=<file> -DOUT=<generated .cpp> -DNAME=<function name>.
file(READ "${IN}" text)
string(LENGTH "${text}" len)
set(content "// Generated from ${IN} by experiments/cmake/embed_text.cmake. Do not edit.\n")
string(APPEND content "#include <string>\n\nnamespace mforge::experiments {\n\nconst std::string& ${NAME}() {\n")
string(APPEND content "  static const std::string text = std::string()")
set(pos 0)
while(pos LESS len)
  string(SUBSTRING "${text}" ${pos} 4000 chunk)
  string(APPEND content "\n      + R\"mforge_text(${chunk})mforge_text\"")
  math(EXPR pos "${pos} + 4000")
endwhile()
string(APPEND content ";\n  return text;\n}\n\n}  // namespace mforge::experiments\n")
file(WRITE "${OUT}.tmp" "${content}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
