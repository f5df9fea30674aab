# clothsense_add_module(<name> [DEPS <public targets>...] [PRIVATE_DEPS <targets>...])
#
# One module = one folder src/<name>/ = one target clothsense::<name>. Its public headers live in
# include/clothsense/<name>/. Every .cpp file in the folder is compiled into the target.
function(clothsense_add_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT srcs)
    return()  # a module folder without sources yet defines no target
  endif()
  set(target clothsense_${name})
  add_library(${target} ${srcs})
  add_library(clothsense::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  target_compile_options(${target} PRIVATE ${CLOTHSENSE_WARNINGS})
  install(TARGETS ${target} EXPORT clothsenseTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()
