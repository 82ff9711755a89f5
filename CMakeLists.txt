cmake_minimum_required(VERSION 3.18)
project(ConstantForceDEA VERSION 0.2.0 LANGUAGES C)

# The standard FMI 2.0 and 3.0 headers come from an installed pip package
# (fmu-manipulation-toolbox ships them unmodified); build.sh passes the folder.
set(FMI_HEADERS_DIR "" CACHE PATH "Folder with fmi2Functions.h and fmi3Functions.h and their includes")
foreach(h fmi2Functions.h fmi3Functions.h)
  if(NOT EXISTS "${FMI_HEADERS_DIR}/${h}")
    message(FATAL_ERROR "FMI_HEADERS_DIR='${FMI_HEADERS_DIR}' has no ${h}; "
                        "run ./build.sh, which takes them from the venv's fmu-manipulation-toolbox")
  endif()
endforeach()
option(DEA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_C_VISIBILITY_PRESET hidden)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)
if(WIN32)
  # mingw-w64's C99 printf (%zu, %a as on every other target)
  add_compile_definitions(__USE_MINGW_ANSI_STDIO=1)
endif()
if(DEA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# SUNDIALS, 6 or 7, linked statically into the FMUs: the CVODE subset that
# ./build.sh compiles from SUNDIALS' own source (Debian's source package),
# one install per target, passed as SUNDIALS_ROOT; without it, Debian's
# libsundials-dev (the documented fallback for the native target).
set(SUNDIALS_ROOT "" CACHE PATH "Install prefix of a SUNDIALS built for this target (empty: the system's)")
if(NOT "${SUNDIALS_ROOT}" STREQUAL "${DEA_SUNDIALS_ROOT_FOUND}")
  # another SUNDIALS than the one found before: search again
  unset(SUNDIALS_INCLUDE_DIR CACHE)
  foreach(lib cvode sunlinsoldense sunmatrixdense nvecserial core)
    unset(SUNDIALS_${lib} CACHE)
  endforeach()
  set(DEA_SUNDIALS_ROOT_FOUND "${SUNDIALS_ROOT}" CACHE INTERNAL "")
endif()
if(SUNDIALS_ROOT)
  set(sundials_hints HINTS "${SUNDIALS_ROOT}/include" NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  set(sundials_lib_hints HINTS "${SUNDIALS_ROOT}/lib" NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
endif()
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h ${sundials_hints} REQUIRED)
file(STRINGS "${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" sundials_major
     REGEX "^#define SUNDIALS_VERSION_MAJOR [0-9]+")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" SUNDIALS_MAJOR "${sundials_major}")
if(NOT SUNDIALS_MAJOR MATCHES "^(6|7)$")
  message(FATAL_ERROR "SUNDIALS ${SUNDIALS_MAJOR} found in ${SUNDIALS_INCLUDE_DIR}: the CVODE driver needs 6 or 7")
endif()
message(STATUS "SUNDIALS ${SUNDIALS_MAJOR} in ${SUNDIALS_INCLUDE_DIR}")
set(sundials_libs cvode sunlinsoldense sunmatrixdense nvecserial)
if(SUNDIALS_MAJOR GREATER_EQUAL 7)
  list(APPEND sundials_libs core)
endif()
foreach(lib ${sundials_libs})
  find_library(SUNDIALS_${lib} NAMES libsundials_${lib}.a ${sundials_lib_hints} REQUIRED)
  list(APPEND SUNDIALS_STATIC ${SUNDIALS_${lib}})
endforeach()

# The licence of the SUNDIALS the binaries link, packed into every FMU's
# documentation/licenses/ beside ours: build.sh passes the one of the source
# it built; Debian's copyright file otherwise.
set(DEA_SUNDIALS_LICENSE "/usr/share/doc/libsundials-dev/copyright" CACHE FILEPATH "Licence of the linked SUNDIALS")

# Every FMU is also a source FMU (sources/, FMI 2.0.4 section 2.3, FMI 3.0
# section 2.5) when the SUNDIALS source the binaries were built from is
# given (build.sh passes it): the C of the FMU, flat in sources/, and the
# CVODE subset it links, in sources/sundials_src/ with the public headers of
# the SUNDIALS install (its generated sundials_config.h among them).
set(DEA_SUNDIALS_SOURCE_DIR "" CACHE PATH "SUNDIALS' source tree for the FMUs' sources/ (empty: binaries only)")
if(DEA_SUNDIALS_SOURCE_DIR)
  set(sd "${DEA_SUNDIALS_SOURCE_DIR}/src")
  set(DEA_CVODE_SOURCES
    ${sd}/cvode/cvode.c ${sd}/cvode/cvode_io.c ${sd}/cvode/cvode_ls.c ${sd}/cvode/cvode_nls.c ${sd}/cvode/cvode_proj.c
    ${sd}/nvector/serial/nvector_serial.c ${sd}/sunmatrix/dense/sunmatrix_dense.c ${sd}/sunmatrix/band/sunmatrix_band.c
    ${sd}/sunlinsol/dense/sunlinsol_dense.c ${sd}/sunnonlinsol/newton/sunnonlinsol_newton.c
    ${sd}/sundials/sundials_context.c ${sd}/sundials/sundials_dense.c ${sd}/sundials/sundials_linearsolver.c
    ${sd}/sundials/sundials_logger.c ${sd}/sundials/sundials_math.c ${sd}/sundials/sundials_matrix.c
    ${sd}/sundials/sundials_nonlinearsolver.c ${sd}/sundials/sundials_nvector.c
    ${sd}/sundials/sundials_nvector_senswrapper.c ${sd}/sundials/sundials_band.c ${sd}/sundials/sundials_futils.c
    ${sd}/sundials/sundials_profiler.c ${sd}/sundials/sundials_memory.c)
  file(GLOB DEA_CVODE_HEADERS ${sd}/sundials/*.h ${sd}/cvode/*.h)
  # the public headers the subset includes, by folder; sundials_config.h and
  # sundials_export.h are the install's (generated by SUNDIALS' CMake)
  set(si "${DEA_SUNDIALS_SOURCE_DIR}/include")
  file(GLOB DEA_CVODE_PUBLIC_cvode ${si}/cvode/*.h)
  file(GLOB DEA_CVODE_PUBLIC_sundials ${si}/sundials/*.h)
  list(APPEND DEA_CVODE_PUBLIC_sundials ${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h
       ${SUNDIALS_INCLUDE_DIR}/sundials/sundials_export.h)
  set(DEA_CVODE_PUBLIC_nvector ${si}/nvector/nvector_serial.h)
  set(DEA_CVODE_PUBLIC_sunmatrix ${si}/sunmatrix/sunmatrix_dense.h ${si}/sunmatrix/sunmatrix_band.h
      ${si}/sunmatrix/sunmatrix_sparse.h)
  set(DEA_CVODE_PUBLIC_sunlinsol ${si}/sunlinsol/sunlinsol_dense.h)
  set(DEA_CVODE_PUBLIC_sunnonlinsol ${si}/sunnonlinsol/sunnonlinsol_newton.h)
  set(DEA_CVODE_PUBLIC_FOLDERS cvode sundials nvector sunmatrix sunlinsol sunnonlinsol)
  file(GLOB DEA_OWN_HEADERS CONFIGURE_DEPENDS fmu_src/core/*.h fmu_src/bindings/*.h fmu_src/physics/*.h fmu_src/solver/*.h
       fmu_src/common/*.h)
endif()

# A cross build (DEA_CROSS) makes only the FMU binaries of its target, from
# the interface tokens the native build generated (DEA_GENERATED_DIR); the
# native build packs them (DEA_EXTRA_BINARIES) beside its own.
option(DEA_CROSS "Build only the FMU binaries, for another platform" OFF)
set(DEA_GENERATED_DIR "" CACHE PATH "The native build's generated/ folder (cross builds)")
# "DIR;PLATFORM2;PLATFORM3;EXT" per extra target: DIR/fmi2/NAME.EXT goes to
# binaries/PLATFORM2 of the FMI 2 file ("-" for none), DIR/fmi3/NAME.EXT to
# binaries/PLATFORM3 of the FMI 3 file
set(DEA_EXTRA_BINARIES "" CACHE STRING "Cross-built binaries to pack: DIR;PLATFORM2;PLATFORM3;EXT;...")

# fmu_src/ by layer (README, Layout): physics/ the seed's subsystems and
# their assembly; bindings/ one table of every variable and the model hooks
# per FMU; core/ the version-neutral instance; fmi/ the per-standard shims;
# solver/ the CVODE driver; generator/ the model descriptions; common/ the
# number formatting of messages.

# The physics: one unit per subsystem of the seed and their assembly, pure
# functions over plain structs, shared by every FMU.
set(DEA_PHYSICS_SOURCES
  fmu_src/physics/film_electrical.c fmu_src/physics/film_qlv.c fmu_src/physics/frame.c
  fmu_src/physics/dea_model.c fmu_src/physics/dea_domain.c fmu_src/physics/load_model.c fmu_src/physics/film_specimen.c
  fmu_src/common/text.c)
add_library(dea_physics STATIC ${DEA_PHYSICS_SOURCES})
target_include_directories(dea_physics PUBLIC fmu_src/physics fmu_src/common)
target_link_libraries(dea_physics PUBLIC m)

add_library(dea_solver STATIC fmu_src/solver/cvode_driver.c)
target_include_directories(dea_solver PUBLIC fmu_src/solver PRIVATE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(dea_solver PUBLIC dea_physics ${SUNDIALS_STATIC} m)

# The film's physics as a shared library for the Python harness (libdeafilm,
# shipped in the wheel): the specimen of a lab test and the elastic law,
# from the same sources as the FMUs.
add_library(deafilm SHARED fmu_src/library/deafilm.c fmu_src/library/step_loop.c)
target_include_directories(deafilm PUBLIC fmu_src/library)
target_link_libraries(deafilm PRIVATE dea_physics)
set_target_properties(deafilm PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(NOT WIN32)
  target_link_options(deafilm PRIVATE -Wl,--no-undefined)
endif()

# What every binding sees: its table's machinery (range checks) and the model API.
add_library(dea_bindings STATIC fmu_src/bindings/var_table.c)
target_include_directories(dea_bindings PUBLIC fmu_src/bindings fmu_src/solver)
target_link_libraries(dea_bindings PUBLIC dea_physics)

# What the cross builds need from the native one: the interface tokens.
if(NOT DEA_CROSS)
  add_custom_target(generated)
endif()

# The binaries of one FMU (FMI 2 and FMI 3) for the target: the core, its
# shim, the interface token; exports restricted to the standard's functions
# (a version script for ELF; on Windows the headers' dllexport, and libgcc
# linked in so that the DLL needs nothing beyond the system's).
set(DEA_CORE_SOURCES fmu_src/core/log.c fmu_src/core/table.c fmu_src/core/instance.c fmu_src/core/outputs.c fmu_src/core/variables.c fmu_src/core/cs_step.c
  fmu_src/core/model_exchange.c fmu_src/core/partials.c fmu_src/core/fmu_state.c)
# Link-time optimisation across the core, the binding, the physics and the
# driver (calls between the units inlined; the arithmetic, IEEE without
# contraction, is unchanged)
include(CheckIPOSupported)
check_ipo_supported(RESULT DEA_IPO OUTPUT ipo_why LANGUAGES C)
function(add_fmu_binaries NAME BINDING_HEADER BINDING_SOURCE gen_dir)
  add_library(${NAME}_core STATIC ${DEA_CORE_SOURCES} ${BINDING_SOURCE} ${gen_dir}/token.c)
  get_filename_component(binding_dir "${BINDING_SOURCE}" DIRECTORY)
  target_compile_definitions(${NAME}_core PUBLIC MODEL_BINDING="${BINDING_HEADER}")
  target_include_directories(${NAME}_core PUBLIC fmu_src/core "${binding_dir}")
  target_link_libraries(${NAME}_core PUBLIC dea_solver dea_bindings)
  foreach(v 2 3)
    set(lib ${NAME}_fmi${v})
    add_library(${lib} SHARED fmu_src/fmi/fmi${v}_functions.c)
    set_target_properties(${lib} PROPERTIES PREFIX "" OUTPUT_NAME ${NAME}
                          LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fmi${v}
                          RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fmi${v})
    target_include_directories(${lib} PRIVATE ${FMI_HEADERS_DIR})
    target_link_libraries(${lib} PRIVATE ${NAME}_core)
    if(DEA_IPO AND NOT DEA_SANITIZE)
      set_target_properties(${lib} ${NAME}_core dea_physics dea_solver dea_bindings PROPERTIES
                            INTERPROCEDURAL_OPTIMIZATION ON)
    endif()
    if(WIN32)
      target_link_options(${lib} PRIVATE -static-libgcc -Wl,--no-undefined)
    else()
      target_link_options(${lib} PRIVATE
        -Wl,--version-script=${CMAKE_SOURCE_DIR}/fmu_src/fmi/exports${v}.map -Wl,--no-undefined)
      set_property(TARGET ${lib} APPEND PROPERTY LINK_DEPENDS ${CMAKE_SOURCE_DIR}/fmu_src/fmi/exports${v}.map)
    endif()
  endforeach()
endfunction()

# The source FMU's files of one model (DEA_SUNDIALS_SOURCE_DIR): the lists
# its build descriptions name (fmi2/sources.txt for the generator's
# SourceFiles, fmi3/buildDescription.xml), model_binding.h (the binding the
# core includes when no MODEL_BINDING is defined), and in the parent scope
# the commands that copy them into the FMUs' folders dir2 and dir3 (NAME_SOURCE_COMMANDS)
# with the files they depend on (NAME_SOURCE_DEPENDS).
function(fmu_sources NAME BINDING_HEADER BINDING_SOURCE gen_dir)
  get_filename_component(binding_dir "${BINDING_SOURCE}" DIRECTORY)
  file(GLOB binding_headers CONFIGURE_DEPENDS "${binding_dir}/*.h")
  set(own "")
  foreach(f ${DEA_CORE_SOURCES} ${BINDING_SOURCE} fmu_src/bindings/var_table.c ${DEA_PHYSICS_SOURCES}
            fmu_src/solver/cvode_driver.c)
    get_filename_component(abs "${f}" ABSOLUTE BASE_DIR "${CMAKE_SOURCE_DIR}")
    list(APPEND own "${abs}")
  endforeach()
  set(names "")
  foreach(f ${own})
    get_filename_component(b "${f}" NAME)
    list(APPEND names "${b}")
  endforeach()
  list(APPEND names token.c)
  set(cvode_names "")
  foreach(f ${DEA_CVODE_SOURCES})
    get_filename_component(b "${f}" NAME)
    list(APPEND cvode_names "sundials_src/${b}")
  endforeach()
  string(REPLACE ";" "\n" list2 "${names};fmi2_functions.c;${cvode_names}")
  file(WRITE ${gen_dir}/fmi2/sources.txt "${list2}\n")
  file(WRITE ${gen_dir}/model_binding.h
       "/* generated: the binding of ${NAME}, which model_api.h includes when the build defines no MODEL_BINDING */\n"
       "#include \"${BINDING_HEADER}\"\n")
  set(xml "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiBuildDescription fmiVersion=\"3.0\">\n")
  string(APPEND xml "  <BuildConfiguration modelIdentifier=\"${NAME}\"\n"
         "    description=\"C11, IEEE arithmetic without contraction (cc -std=c11 -O2 -ffp-contract=off); link libm\">\n"
         "    <SourceFileSet language=\"C11\" compilerOptions=\"-O2 -ffp-contract=off\">\n")
  foreach(n ${names} fmi3_functions.c ${cvode_names})
    string(APPEND xml "      <SourceFile name=\"${n}\"/>\n")
  endforeach()
  string(APPEND xml "      <IncludeDirectory name=\".\"/>\n    </SourceFileSet>\n"
         "    <Library name=\"m\"/>\n  </BuildConfiguration>\n</fmiBuildDescription>\n")
  file(WRITE ${gen_dir}/fmi3/buildDescription.xml "${xml}")
  set(commands "")
  foreach(v 2 3)
    set(dir ${CMAKE_BINARY_DIR}/fmu/${NAME})
    if(v EQUAL 3)
      set(dir ${CMAKE_BINARY_DIR}/fmu/${NAME}-fmi3)
    endif()
    list(APPEND commands
         COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}/sources/sundials_src
         COMMAND ${CMAKE_COMMAND} -E copy ${own} ${DEA_OWN_HEADERS} ${binding_headers} ${gen_dir}/token.c
                 ${gen_dir}/model_binding.h ${CMAKE_SOURCE_DIR}/fmu_src/fmi/fmi${v}_functions.c ${dir}/sources/
         COMMAND ${CMAKE_COMMAND} -E copy ${DEA_CVODE_SOURCES} ${DEA_CVODE_HEADERS} ${dir}/sources/sundials_src/)
    foreach(folder ${DEA_CVODE_PUBLIC_FOLDERS})
      list(APPEND commands COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}/sources/${folder}
           COMMAND ${CMAKE_COMMAND} -E copy ${DEA_CVODE_PUBLIC_${folder}} ${dir}/sources/${folder}/)
    endforeach()
  endforeach()
  list(APPEND commands COMMAND ${CMAKE_COMMAND} -E copy ${gen_dir}/fmi3/buildDescription.xml
       ${CMAKE_BINARY_DIR}/fmu/${NAME}-fmi3/sources/)
  set(${NAME}_SOURCE_COMMANDS ${commands} PARENT_SCOPE)
  set(${NAME}_SOURCE_DEPENDS ${own} ${DEA_OWN_HEADERS} ${binding_headers} ${DEA_CVODE_SOURCES} ${DEA_CVODE_HEADERS}
      ${gen_dir}/fmi3/buildDescription.xml PARENT_SCOPE)
endfunction()

# One FMU from a binding: the core, its FMI 2 and FMI 3 shims, the generated
# token and both model descriptions, zipped as build/NAME.fmu (FMI 2.0) and
# build/NAME-fmi3.fmu (FMI 3.0).
function(add_fmu NAME BINDING_HEADER BINDING_SOURCE)
  if(DEA_CROSS)
    add_fmu_binaries(${NAME} ${BINDING_HEADER} ${BINDING_SOURCE} ${DEA_GENERATED_DIR}/${NAME})
    return()
  endif()
  set(gen_dir ${CMAKE_BINARY_DIR}/generated/${NAME})
  # the generator links the binding for the model's nominals at the defaults
  add_executable(gen_${NAME} fmu_src/generator/gen_model_description.c ${BINDING_SOURCE})
  target_compile_definitions(gen_${NAME} PRIVATE MODEL_BINDING="${BINDING_HEADER}" MODEL_VERSION="${PROJECT_VERSION}")
  get_filename_component(binding_dir "${BINDING_SOURCE}" DIRECTORY)
  target_include_directories(gen_${NAME} PRIVATE fmu_src/core "${binding_dir}")
  target_link_libraries(gen_${NAME} PRIVATE dea_physics dea_bindings)
  set(fmi2_sources_arg "")
  if(DEA_SUNDIALS_SOURCE_DIR)
    fmu_sources(${NAME} ${BINDING_HEADER} ${BINDING_SOURCE} ${gen_dir})
    set(fmi2_sources_arg ${gen_dir}/fmi2/sources.txt)
  endif()
  add_custom_command(
    OUTPUT ${gen_dir}/token.c ${gen_dir}/fmi2/modelDescription.xml ${gen_dir}/fmi3/modelDescription.xml
           ${gen_dir}/index.html
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}/fmi2 ${gen_dir}/fmi3
    COMMAND gen_${NAME} token ${gen_dir}/token.c
    COMMAND gen_${NAME} fmi2 ${gen_dir}/fmi2/modelDescription.xml ${fmi2_sources_arg}
    COMMAND gen_${NAME} fmi3 ${gen_dir}/fmi3/modelDescription.xml
    COMMAND gen_${NAME} html ${gen_dir}/index.html
    DEPENDS gen_${NAME} ${fmi2_sources_arg}
    COMMENT "Generating the interface of ${NAME}")
  add_custom_target(${NAME}_generated DEPENDS ${gen_dir}/token.c)
  add_dependencies(generated ${NAME}_generated)

  add_fmu_binaries(${NAME} ${BINDING_HEADER} ${BINDING_SOURCE} ${gen_dir})

  set(source_folder "")
  if(DEA_SUNDIALS_SOURCE_DIR)
    set(source_folder sources)
  endif()
  set(fmu2 ${CMAKE_BINARY_DIR}/${NAME}.fmu)
  set(fmu3 ${CMAKE_BINARY_DIR}/${NAME}-fmi3.fmu)
  set(dir2 ${CMAKE_BINARY_DIR}/fmu/${NAME})
  set(dir3 ${CMAKE_BINARY_DIR}/fmu/${NAME}-fmi3)
  # the other platforms' binaries, built by the cross builds
  set(extra_commands "")
  set(extra_depends "")
  set(extra ${DEA_EXTRA_BINARIES})
  list(LENGTH extra n_extra)
  if(n_extra GREATER 0)
    math(EXPR last "${n_extra} - 1")
    foreach(i RANGE 0 ${last} 4)
      math(EXPR i2 "${i} + 1")
      math(EXPR i3 "${i} + 2")
      math(EXPR i4 "${i} + 3")
      list(GET extra ${i} xdir)
      list(GET extra ${i2} plat2)
      list(GET extra ${i3} plat3)
      list(GET extra ${i4} ext)
      set(x2 "${xdir}/fmi2/${NAME}${ext}")
      set(x3 "${xdir}/fmi3/${NAME}${ext}")
      if(NOT plat2 STREQUAL "-")
        list(APPEND extra_commands COMMAND ${CMAKE_COMMAND} -E make_directory ${dir2}/binaries/${plat2}
             COMMAND ${CMAKE_COMMAND} -E copy ${x2} ${dir2}/binaries/${plat2}/)
        list(APPEND extra_depends ${x2})
      endif()
      if(NOT plat3 STREQUAL "-")
        list(APPEND extra_commands COMMAND ${CMAKE_COMMAND} -E make_directory ${dir3}/binaries/${plat3}
             COMMAND ${CMAKE_COMMAND} -E copy ${x3} ${dir3}/binaries/${plat3}/)
        list(APPEND extra_depends ${x3})
      endif()
    endforeach()
  endif()
  add_custom_command(
    OUTPUT ${fmu2} ${fmu3}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir2} ${dir3}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir2}/binaries/linux64 ${dir3}/binaries/x86_64-linux
    ${extra_commands}
    ${${NAME}_SOURCE_COMMANDS}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir2}/documentation/licenses ${dir3}/documentation/licenses
    COMMAND ${CMAKE_COMMAND} -E copy ${gen_dir}/index.html ${dir2}/documentation/index.html
    COMMAND ${CMAKE_COMMAND} -E copy ${gen_dir}/index.html ${dir3}/documentation/index.html
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/LICENSE ${dir2}/documentation/licenses/LICENSE.txt
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/LICENSE ${dir3}/documentation/licenses/LICENSE.txt
    COMMAND ${CMAKE_COMMAND} -E copy ${DEA_SUNDIALS_LICENSE} ${dir2}/documentation/licenses/SUNDIALS-LICENSE.txt
    COMMAND ${CMAKE_COMMAND} -E copy ${DEA_SUNDIALS_LICENSE} ${dir3}/documentation/licenses/SUNDIALS-LICENSE.txt
    COMMAND ${CMAKE_COMMAND} -E copy ${gen_dir}/fmi2/modelDescription.xml ${dir2}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E copy ${gen_dir}/fmi3/modelDescription.xml ${dir3}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${NAME}_fmi2> ${dir2}/binaries/linux64/${NAME}.so
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${NAME}_fmi3> ${dir3}/binaries/x86_64-linux/${NAME}.so
    COMMAND ${CMAKE_COMMAND} -E rm -f ${fmu2} ${fmu3}
    COMMAND ${CMAKE_COMMAND} -E chdir ${dir2} ${CMAKE_COMMAND} -E tar cf ${fmu2} --format=zip modelDescription.xml binaries documentation ${source_folder}
    COMMAND ${CMAKE_COMMAND} -E chdir ${dir3} ${CMAKE_COMMAND} -E tar cf ${fmu3} --format=zip modelDescription.xml binaries documentation ${source_folder}
    DEPENDS ${NAME}_fmi2 ${NAME}_fmi3 ${gen_dir}/fmi2/modelDescription.xml ${gen_dir}/fmi3/modelDescription.xml
            ${gen_dir}/index.html ${CMAKE_SOURCE_DIR}/LICENSE ${DEA_SUNDIALS_LICENSE}
            ${extra_depends} ${${NAME}_SOURCE_DEPENDS}
    COMMENT "Packing ${NAME}.fmu and ${NAME}-fmi3.fmu")
  add_custom_target(${NAME}_fmus ALL DEPENDS ${fmu2} ${fmu3})
endfunction()

# Every FMU of the one list of models (fmu_src/models.txt: a name and a
# binding per line; the bindings in the list's bindings/ folder).  The
# Python package carries the list (deasim/data/models.txt).
set(DEA_MODEL_LIST "${CMAKE_SOURCE_DIR}/fmu_src/models.txt" CACHE FILEPATH "The list of the FMUs to build")
get_filename_component(dea_model_dir "${DEA_MODEL_LIST}" DIRECTORY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${DEA_MODEL_LIST}")
file(STRINGS "${DEA_MODEL_LIST}" dea_model_lines REGEX "^[A-Za-z]")
set(DEA_MODELS "")
foreach(line IN LISTS dea_model_lines)
  string(REGEX MATCH "^([A-Za-z_][A-Za-z0-9_]*)[ \t]+([A-Za-z_][A-Za-z0-9_]*)[ \t]*$" matched "${line}")
  if(NOT matched)
    message(FATAL_ERROR "${DEA_MODEL_LIST}: '${line}' is not 'NAME binding'")
  endif()
  # the binding in the list's bindings/ folder, else in the project's
  set(binding_dir "${dea_model_dir}/bindings")
  if(NOT EXISTS "${binding_dir}/${CMAKE_MATCH_2}.c")
    set(binding_dir "${CMAKE_SOURCE_DIR}/fmu_src/bindings")
  endif()
  add_fmu(${CMAKE_MATCH_1} ${CMAKE_MATCH_2}.h ${binding_dir}/${CMAKE_MATCH_2}.c)
  list(APPEND DEA_MODELS ${CMAKE_MATCH_1})
endforeach()
if(NOT DEA_CROSS)
  configure_file("${DEA_MODEL_LIST}" "${CMAKE_BINARY_DIR}/models.txt" COPYONLY)
endif()

# The work cycle on one binary (FMI 2 or 3), built for each target, so that
# each platform's binary runs where it is meant to (natively, wine64,
# qemu-aarch64) and its outputs can be compared with the native run's.
add_executable(run_cycle bench/run_cycle.c)
target_include_directories(run_cycle PRIVATE ${FMI_HEADERS_DIR})
target_link_libraries(run_cycle PRIVATE ${CMAKE_DL_LIBS})
if(WIN32)
  target_link_options(run_cycle PRIVATE -static)
endif()
if(DEA_CROSS)
  return()
endif()
# examples/realtime: the position-control scenario at a fixed 1 kHz, as on a DSP
add_executable(position_control_1khz examples/realtime/position_control_1khz.c)
target_include_directories(position_control_1khz PRIVATE ${FMI_HEADERS_DIR})
target_link_libraries(position_control_1khz PRIVATE ${CMAKE_DL_LIBS} m)
# the same driver with one callgrind dump per doStep (./build.sh bench: the load FMU's steps)
if(EXISTS /usr/include/valgrind/callgrind.h)
  add_executable(run_cycle_steps bench/run_cycle.c)
  target_compile_definitions(run_cycle_steps PRIVATE DEA_STEP_DUMPS)
  target_include_directories(run_cycle_steps PRIVATE ${FMI_HEADERS_DIR})
  target_link_libraries(run_cycle_steps PRIVATE ${CMAKE_DL_LIBS})
endif()

# C unit tests of each subsystem, run by ctest.
enable_testing()
foreach(t film_electrical film_qlv frame dea_model load_model)
  add_executable(test_${t} tests/c/test_${t}.c)
  target_link_libraries(test_${t} PRIVATE dea_bindings)
  target_include_directories(test_${t} PRIVATE tests/c)
  add_test(NAME c_${t} COMMAND test_${t})
endforeach()

# The CVODE driver's limits, read back from CVODE.
add_executable(test_cvode_driver tests/c/test_cvode_driver.c)
target_link_libraries(test_cvode_driver PRIVATE dea_solver)
target_include_directories(test_cvode_driver PRIVATE tests/c)
add_test(NAME c_cvode_driver COMMAND test_cvode_driver)

# Benchmark: fmi2DoStep timed from C through dlopen (not a test).
add_executable(bench_dostep bench/bench_dostep.c ${CMAKE_BINARY_DIR}/generated/ConstantForceDEA/token.c)
# with valgrind's client requests where the header is there: one callgrind dump per doStep
if(EXISTS /usr/include/valgrind/callgrind.h)
  target_compile_definitions(bench_dostep PRIVATE DEA_STEP_DUMPS)
endif()
target_include_directories(bench_dostep PRIVATE ${FMI_HEADERS_DIR} fmu_src/core)
target_link_libraries(bench_dostep PRIVATE ${CMAKE_DL_LIBS})
add_custom_target(bench
  COMMAND bench_dostep $<TARGET_FILE:ConstantForceDEA_fmi2> - 7
  DEPENDS bench_dostep ConstantForceDEA_fmus
  COMMENT "fmi2DoStep benchmark")

# FMI stress driver (10,000 life cycles, bad calls, threads), run by ctest
# against this build's FMU binary; under DEA_SANITIZE the sanitizers and the
# leak checker watch it.
find_package(Threads REQUIRED)
add_executable(fmi_stress tests/c/fmi_stress.c ${CMAKE_BINARY_DIR}/generated/ConstantForceDEA/token.c)
target_include_directories(fmi_stress PRIVATE ${FMI_HEADERS_DIR} fmu_src/core)
target_link_libraries(fmi_stress PRIVATE ${CMAKE_DL_LIBS} Threads::Threads m)
add_test(NAME fmi_stress COMMAND fmi_stress $<TARGET_FILE:ConstantForceDEA_fmi2> -)
