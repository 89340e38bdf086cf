# Cross toolchain for the firmware: Debian's riscv64-unknown-elf GCC with picolibc.
# -march=rv32imf -mabi=ilp32f selects the rv32imf/ilp32f multilib (do not add _zicsr:
# GCC 12 then picks the rv64 libraries; F implies Zicsr for the assembler anyway).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR riscv32)
set(CMAKE_C_COMPILER riscv64-unknown-elf-gcc)
set(CMAKE_ASM_COMPILER riscv64-unknown-elf-gcc)
set(CMAKE_OBJCOPY riscv64-unknown-elf-objcopy)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(GRUG_RV_FLAGS "-march=rv32imf -mabi=ilp32f --specs=picolibc.specs")
set(CMAKE_C_FLAGS_INIT "${GRUG_RV_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${GRUG_RV_FLAGS}")
# The link line already carries CMAKE_C_FLAGS (with the specs file, which GCC refuses twice).
set(CMAKE_EXE_LINKER_FLAGS_INIT "-nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
