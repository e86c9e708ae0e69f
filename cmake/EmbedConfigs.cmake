# Writes a C++ source holding the built-in manipulator descriptions, so that the programs find
# them without depending on where they are installed. Run in script mode:
#   cmake -DOUT=file.cpp -DCONFIG_DIR=dir -P EmbedConfigs.cmake
set(body "// Generated from resources/configs by cmake/EmbedConfigs.cmake. Do not edit.\nnamespace vgt::builtin {\nstruct Entry { const char* name; const char* text; };\nextern const Entry kEntries[];\nextern const int kEntryCount;\nconst Entry kEntries[] = {\n")
set(count 0)
file(GLOB CONFIGS "${CONFIG_DIR}/*.json")
list(SORT CONFIGS)
foreach(file IN LISTS CONFIGS)
  get_filename_component(name "${file}" NAME_WE)
  file(READ "${file}" text)
  string(APPEND body "  {\"${name}\", R\"vgtjson(${text})vgtjson\"},\n")
  math(EXPR count "${count} + 1")
endforeach()
string(APPEND body "};\nconst int kEntryCount = ${count};\n}  // namespace vgt::builtin\n")
file(WRITE "${OUT}.tmp" "${body}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
