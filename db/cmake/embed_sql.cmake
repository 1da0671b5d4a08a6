# Writes a C++ source holding the migration scripts as raw string literals, in order:
#   cmake -DOUTPUT=<file.cpp> -DSCRIPTS=<a.sql;b.sql> -P embed_sql.cmake
# The i-th script (from 1) must be named NNNN_<what>.sql with NNNN = i: the file name is the
# schema version it produces.
set(body "")
set(index 0)
foreach(script IN LISTS SCRIPTS)
  math(EXPR index "${index} + 1")
  get_filename_component(name "${script}" NAME)
  string(SUBSTRING "${name}" 0 4 prefix)
  math(EXPR expected "${index}" OUTPUT_FORMAT DECIMAL)
  string(LENGTH "${expected}" digits)
  while(digits LESS 4)
    set(expected "0${expected}")
    string(LENGTH "${expected}" digits)
  endwhile()
  if(NOT prefix STREQUAL expected)
    message(FATAL_ERROR "migration ${name}: expected the prefix ${expected}_ (scripts in order)")
  endif()
  file(READ "${script}" sql)
  string(FIND "${sql}" ")hitchsql\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "migration ${name} contains the raw-string delimiter")
  endif()
  string(APPEND body "    {\"${name}\", R\"hitchsql(${sql})hitchsql\"},\n")
endforeach()
set(text "// Generated from db/schema/*.sql by db/cmake/embed_sql.cmake: do not edit.
#include \"migrations.hpp\"

namespace hitch::db::detail {
namespace {
constexpr Migration kMigrations[] = {
${body}};
}  // namespace

std::span<const Migration> migrations() noexcept { return kMigrations; }

}  // namespace hitch::db::detail
")
file(WRITE "${OUTPUT}.tmp" "${text}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
