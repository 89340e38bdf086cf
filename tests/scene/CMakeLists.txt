grug_add_gtest(test_scene_loader SOURCES test_gltf_loader.cpp LIBS grug_scene SYSTEMC)
grug_add_gtest(test_scene_builders SOURCES test_builders.cpp layout_check.c LIBS grug_scene SYSTEMC)
grug_add_gtest(test_scene_tracers SOURCES test_tracers.cpp traverse_check.c LIBS grug_scene TIMEOUT 120 SYSTEMC)
grug_add_gtest(test_scene_cache SOURCES test_scene_cache.cpp LIBS grug_scene SYSTEMC)
# Like the firmware: the traversal headers are compiled (as C too) without FMA contraction.
target_compile_options(test_scene_tracers PRIVATE -ffp-contract=off)
# The shared traversal headers compile for the firmware's target as they are (RV32IMF).
if(GRUG_RISCV_GCC)
  add_test(NAME SceneFirmwareHeaders.CompileForRv32
    COMMAND ${GRUG_RISCV_GCC} -march=rv32imf -mabi=ilp32f --specs=picolibc.specs -O2
            -ffp-contract=off -Wall -Wextra -Werror -I${PROJECT_SOURCE_DIR}
            -c ${CMAKE_CURRENT_SOURCE_DIR}/traverse_check.c
            -o ${CMAKE_CURRENT_BINARY_DIR}/traverse_check.rv32.o)
  set_tests_properties(SceneFirmwareHeaders.CompileForRv32 PROPERTIES LABELS quick)
endif()

grug_apply_timeouts()
