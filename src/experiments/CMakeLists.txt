# One driver per [Diss] experiment: builds data with simulation/, runs a skill, scores it, writes the report.
# Links every module that exists.
set(exp_deps)
foreach(m IN LISTS CLOTHSENSE_MODULES)
  if(NOT m STREQUAL "experiments" AND TARGET clothsense::${m})
    list(APPEND exp_deps clothsense::${m})
  endif()
endforeach()
clothsense_add_module(experiments DEPS ${exp_deps} nlohmann_json::nlohmann_json opencv_imgcodecs)
