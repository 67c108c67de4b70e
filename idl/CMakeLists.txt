# The bus types: idlc generates C (hence LANGUAGES C CXX at the top level).
# idlc_generate() makes an INTERFACE library whose generated .c would be compiled again
# into every target that links it; twinspin_idl compiles it once.
idlc_generate(TARGET twinspin_idl_generated FILES ${CMAKE_CURRENT_SOURCE_DIR}/twinspin.idl
              WARNINGS no-implicit-extensibility)
add_library(twinspin_idl STATIC)
target_link_libraries(twinspin_idl PRIVATE twinspin_idl_generated PUBLIC CycloneDDS::ddsc)
# Generated code: its headers are system headers for the compiler and clang-tidy.
target_include_directories(twinspin_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
