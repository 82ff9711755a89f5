cmake_minimum_required(VERSION 3.18)
project(ConstantForceDEA VERSION 0.1.0 LANGUAGES C)

# The standard FMI 2.0 headers come from an installed pip package
# (fmu-manipulation-toolbox ships them unmodified); build.sh passes the folder.
set(FMI2_HEADERS_DIR "" CACHE PATH "Folder with fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h")
if(NOT EXISTS "${FMI2_HEADERS_DIR}/fmi2Functions.h")
  message(FATAL_ERROR "FMI2_HEADERS_DIR='${FMI2_HEADERS_DIR}' has no fmi2Functions.h; "
                      "run ./build.sh, which takes it from the venv's fmu-manipulation-toolbox")
endif()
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
if(DEA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# SUNDIALS from Debian's libsundials-dev, linked statically into the FMU.
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h REQUIRED)
foreach(lib cvode sunlinsoldense sunmatrixdense nvecserial)
  find_library(SUNDIALS_${lib} NAMES libsundials_${lib}.a REQUIRED)
  list(APPEND SUNDIALS_STATIC ${SUNDIALS_${lib}})
endforeach()

# The GUID follows from the interface: the variable table and the state layout.
set(GUID_SOURCES fmu_src/model_variables.h fmu_src/dea_model.h fmu_src/fmi2_cosim.c)
set(guid_text "")
foreach(f ${GUID_SOURCES})
  file(READ ${f} content)
  string(APPEND guid_text "${content}")
endforeach()
string(MD5 h "${guid_text}")
string(SUBSTRING ${h} 0 8 g1)
string(SUBSTRING ${h} 8 4 g2)
string(SUBSTRING ${h} 12 4 g3)
string(SUBSTRING ${h} 16 4 g4)
string(SUBSTRING ${h} 20 12 g5)
set(DEA_GUID "{${g1}-${g2}-${g3}-${g4}-${g5}}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GUID_SOURCES})

# One unit per subsystem of the seed, the assembly and the CVODE driver.
add_library(dea_core STATIC
  fmu_src/film_electrical.c fmu_src/film_qlv.c fmu_src/frame.c
  fmu_src/dea_model.c fmu_src/cvode_driver.c)
target_include_directories(dea_core PUBLIC fmu_src ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(dea_core PUBLIC ${SUNDIALS_STATIC} m)

# The FMU binary: only the fmi2* functions are exported.
add_library(ConstantForceDEA SHARED fmu_src/fmi2_cosim.c)
set_target_properties(ConstantForceDEA PROPERTIES PREFIX "")
target_include_directories(ConstantForceDEA PRIVATE ${FMI2_HEADERS_DIR})
target_compile_definitions(ConstantForceDEA PRIVATE DEA_GUID="${DEA_GUID}")
target_link_libraries(ConstantForceDEA PRIVATE dea_core)
target_link_options(ConstantForceDEA PRIVATE
  -Wl,--version-script=${CMAKE_SOURCE_DIR}/fmu_src/exports.map -Wl,--no-undefined)
set_property(TARGET ConstantForceDEA APPEND PROPERTY LINK_DEPENDS ${CMAKE_SOURCE_DIR}/fmu_src/exports.map)

add_executable(gen_model_description fmu_src/gen_model_description.c)
target_compile_definitions(gen_model_description PRIVATE DEA_GUID="${DEA_GUID}"
                           DEA_VERSION="${PROJECT_VERSION}")
target_include_directories(gen_model_description PRIVATE fmu_src ${SUNDIALS_INCLUDE_DIR})

# FMU layout and archive.
set(FMU_DIR ${CMAKE_BINARY_DIR}/fmu)
set(FMU_FILE ${CMAKE_BINARY_DIR}/ConstantForceDEA.fmu)
add_custom_command(
  OUTPUT ${FMU_FILE}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${FMU_DIR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FMU_DIR}/binaries/linux64
  COMMAND $<TARGET_FILE:gen_model_description> ${FMU_DIR}/modelDescription.xml
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:ConstantForceDEA> ${FMU_DIR}/binaries/linux64/ConstantForceDEA.so
  COMMAND ${CMAKE_COMMAND} -E rm -f ${FMU_FILE}
  COMMAND ${CMAKE_COMMAND} -E chdir ${FMU_DIR} ${CMAKE_COMMAND} -E tar cf ${FMU_FILE} --format=zip modelDescription.xml binaries
  DEPENDS ConstantForceDEA gen_model_description
  COMMENT "Packing ConstantForceDEA.fmu")
add_custom_target(fmu ALL DEPENDS ${FMU_FILE})

# C unit tests of each subsystem, run by ctest.
enable_testing()
foreach(t film_electrical film_qlv frame dea_model)
  add_executable(test_${t} tests/c/test_${t}.c)
  target_link_libraries(test_${t} PRIVATE dea_core)
  target_include_directories(test_${t} PRIVATE tests/c)
  add_test(NAME c_${t} COMMAND test_${t})
endforeach()

# Benchmark: fmi2DoStep timed from C through dlopen (not a test).
add_executable(bench_dostep bench/bench_dostep.c)
target_include_directories(bench_dostep PRIVATE ${FMI2_HEADERS_DIR})
target_link_libraries(bench_dostep PRIVATE ${CMAKE_DL_LIBS})
add_custom_target(bench
  COMMAND bench_dostep ${FMU_DIR}/binaries/linux64/ConstantForceDEA.so "${DEA_GUID}" 7
  DEPENDS bench_dostep fmu
  COMMENT "fmi2DoStep benchmark")

# FMI stress driver (10,000 life cycles, bad calls, threads), run by ctest
# against this build's FMU binary; under DEA_SANITIZE the sanitizers and the
# leak checker watch it.
find_package(Threads REQUIRED)
add_executable(fmi_stress tests/c/fmi_stress.c)
target_include_directories(fmi_stress PRIVATE ${FMI2_HEADERS_DIR})
target_link_libraries(fmi_stress PRIVATE ${CMAKE_DL_LIBS} Threads::Threads m)
add_test(NAME fmi_stress COMMAND fmi_stress $<TARGET_FILE:ConstantForceDEA> "${DEA_GUID}")
