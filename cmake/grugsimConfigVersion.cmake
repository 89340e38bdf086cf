# grugsim's package version file: the basic one (0.x: SameMinorVersion), except that the
# firmware component is also found from a cross build for the RV32 cores, whose pointers are
# 32-bit while the installed libraries' are the host's.
include("${CMAKE_CURRENT_LIST_DIR}/grugsimConfigVersionBasic.cmake")
if(PACKAGE_VERSION_UNSUITABLE AND CMAKE_SYSTEM_PROCESSOR STREQUAL "riscv32")
  string(REGEX REPLACE " \\([0-9]+bit\\)$" "" PACKAGE_VERSION "${PACKAGE_VERSION}")
  set(PACKAGE_VERSION_UNSUITABLE FALSE)
endif()
