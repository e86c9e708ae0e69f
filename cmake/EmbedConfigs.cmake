# Writes a C++ source holding the built-in manipulator descriptions and the cells they may name
# (resources/configs/obstacles), so that the programs find them without depending on where they
# are installed. Run in script mode:
#   cmake -DOUT=file.cpp -DCONFIG_DIR=dir -P EmbedConfigs.cmake
set(body "// Generated from resources/configs by cmake/EmbedConfigs.cmake. Do not edit.\nnamespace vgt::builtin {\nstruct Entry { const char* name; const char* text; };\nextern const Entry kEntries[];\nextern const int kEntryCount;\nextern const Entry kCells[];\nextern const int kCellCount;\n")
# name: the file name without .json (descriptions) or the path under CONFIG_DIR (cells).
function(vgt_embed_table array counter glob strip)
  set(count 0)
  set(rows "")
  file(GLOB files "${CONFIG_DIR}/${glob}")
  list(SORT files)
  foreach(file IN LISTS files)
    if(strip)
      get_filename_component(name "${file}" NAME_WE)
    else()
      file(RELATIVE_PATH name "${CONFIG_DIR}" "${file}")
    endif()
    file(READ "${file}" text)
    string(APPEND rows "  {\"${name}\", R\"vgtjson(${text})vgtjson\"},\n")
    math(EXPR count "${count} + 1")
  endforeach()
  # An empty array is ill-formed C++: a placeholder row that no name matches.
  if(count EQUAL 0)
    set(rows "  {\"\", \"\"},\n")
  endif()
  set(body "${body}const Entry ${array}[] = {\n${rows}};\nconst int ${counter} = ${count};\n" PARENT_SCOPE)
endfunction()
vgt_embed_table(kEntries kEntryCount "*.json" TRUE)
vgt_embed_table(kCells kCellCount "obstacles/*.json" FALSE)
string(APPEND body "}  // namespace vgt::builtin\n")
file(WRITE "${OUT}.tmp" "${body}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
