# The bus types: idlc generates C (hence LANGUAGES C CXX at the top level).
idlc_generate(TARGET twinspin_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/twinspin.idl
              WARNINGS no-implicit-extensibility)
# Generated code: its headers are system headers for the compiler and clang-tidy.
set_target_properties(twinspin_idl PROPERTIES SYSTEM TRUE)
