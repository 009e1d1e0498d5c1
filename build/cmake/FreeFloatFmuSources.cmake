# freefloat_fmu_sources(<name> <stage> <model target> <libs...>)
#
# Stages <stage>/sources, the sources/ folder of FMU <name> (DESIGN §12), with
# build/fmu_sources.py: the compilation units of the model target, of the FMI runtime and of
# every library of the project it links (walked through LINK_LIBRARIES), the headers they
# include (with Eigen's, from its imported target), the SUNDIALS subset that build/setup.sh keeps
# in .deps when FreeFloat::cvode is linked, licences and a CMakeLists.txt. Leaves
# <stage>/source_files.txt (the units, for <SourceFiles> of modelDescription.xml) and
# <stage>/sources.stamp (touched by every staging, for the packaging to depend on).
include_guard(GLOBAL)

set(FREEFLOAT_FMU_SOURCES_PY "${CMAKE_CURRENT_LIST_DIR}/../fmu_sources.py" CACHE INTERNAL "")

# Appends the sources and include directories of target tgt and of the project targets it
# links to the variables units, includes and thirds (names of imported targets met).
function(_ff_walk tgt)
  get_target_property(real ${tgt} ALIASED_TARGET)
  if(real)
    set(tgt ${real})
  endif()
  get_property(seen GLOBAL PROPERTY _ff_walk_seen)
  if(tgt IN_LIST seen)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY _ff_walk_seen ${tgt})
  get_target_property(imported ${tgt} IMPORTED)
  if(imported)
    set_property(GLOBAL APPEND PROPERTY _ff_walk_thirds ${tgt})
    return()
  endif()
  get_target_property(dir ${tgt} SOURCE_DIR)
  get_target_property(type ${tgt} TYPE)
  set(props INTERFACE_INCLUDE_DIRECTORIES INTERFACE_LINK_LIBRARIES)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    list(APPEND props SOURCES INCLUDE_DIRECTORIES LINK_LIBRARIES)
  endif()
  foreach(prop IN LISTS props)
    get_target_property(values ${tgt} ${prop})
    if(NOT values)
      continue()
    endif()
    foreach(v IN LISTS values)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" v "${v}")
      if(v MATCHES "^\\$<TARGET_OBJECTS:")
        continue()  # the objects of a target walked on its own
      endif()
      if(prop MATCHES "LINK_LIBRARIES$")
        if(TARGET ${v})
          _ff_walk(${v})
        endif()
      elseif(prop STREQUAL "SOURCES")
        get_filename_component(v "${v}" ABSOLUTE BASE_DIR "${dir}")
        set_property(GLOBAL APPEND PROPERTY _ff_walk_units "${v}")
      else()
        set_property(GLOBAL APPEND PROPERTY _ff_walk_includes "${v}")
      endif()
    endforeach()
  endforeach()
endfunction()

function(freefloat_fmu_sources name stage model)
  _ff_fmu_sources(${name} "${stage}" 2 ${model} ${ARGN})
endfunction()

# The same for the FMI 3.0 FMU of <name> (DESIGN §19): the fmi3 runtime's units, the fmi3*
# exports, sources/buildDescription.xml.
function(freefloat_fmu_sources_fmi3 name stage model)
  _ff_fmu_sources(${name} "${stage}" 3 ${model} ${ARGN})
endfunction()

function(_ff_fmu_sources name stage fmi model)
  foreach(p seen thirds units includes)
    set_property(GLOBAL PROPERTY _ff_walk_${p} "")
  endforeach()
  if(fmi EQUAL 3)
    set(runtime freefloat_fmi3_runtime)
  else()
    set(runtime freefloat_fmi_runtime)
  endif()
  foreach(tgt ${model} ${runtime} ${ARGN})
    _ff_walk(${tgt})
  endforeach()
  get_property(units GLOBAL PROPERTY _ff_walk_units)
  get_property(includes GLOBAL PROPERTY _ff_walk_includes)
  get_property(thirds GLOBAL PROPERTY _ff_walk_thirds)
  list(FILTER units INCLUDE REGEX "\\.(c|cc|cpp)$")
  list(REMOVE_DUPLICATES units)
  list(REMOVE_DUPLICATES includes)
  set(args --name ${name} --out "${stage}/sources" --list "${stage}/source_files.txt"
           --stamp "${stage}/sources.stamp" --depfile "${stage}/sources.d"
           --root "${PROJECT_SOURCE_DIR}")
  if(fmi EQUAL 3)
    list(APPEND args --fmi 3)
  endif()
  foreach(u IN LISTS units)
    list(APPEND args --unit "${u}")
  endforeach()
  foreach(i IN LISTS includes)
    list(APPEND args --include "${i}")
  endforeach()
  if("Eigen3::Eigen" IN_LIST thirds)
    get_target_property(eigen Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
    list(APPEND args --eigen "${eigen}")
    foreach(lic /usr/share/doc/libeigen3-dev/copyright /usr/share/common-licenses/MPL-2.0)
      if(EXISTS "${lic}")
        list(APPEND args --eigen-licence "${lic}")
      endif()
    endforeach()
  endif()
  if("FreeFloat::cvode" IN_LIST thirds)
    set(src "${PROJECT_SOURCE_DIR}/.deps/src/sundials")
    set(win "${PROJECT_SOURCE_DIR}/.deps/sundials-win64")
    if(NOT EXISTS "${win}/sundials_sources.txt" OR NOT EXISTS "${src}/LICENSE")
      message(FATAL_ERROR "FreeFloat: ${name}.fmu ships CVODE and ARKODE in sources/, but "
        "${src} or ${win}/sundials_sources.txt is missing: run build/setup.sh")
    endif()
    list(APPEND args --cvode "${src}" --cvode-include "${win}/include"
                     --cvode-units "${win}/sundials_sources.txt")
  endif()
  add_custom_command(
    OUTPUT "${stage}/sources.stamp" "${stage}/source_files.txt"
    COMMAND "${FREEFLOAT_PYTHON}" "${FREEFLOAT_FMU_SOURCES_PY}" ${args}
    DEPENDS "${FREEFLOAT_FMU_SOURCES_PY}"
    DEPFILE "${stage}/sources.d"
    COMMENT "Staging sources/ of ${name}" VERBATIM)
endfunction()
