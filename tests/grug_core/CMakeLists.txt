# The GrUG arithmetic (models/grug_core/): hash, projection, hash-table cache, instruction decode.
grug_add_gtest(test_grug_hash SOURCES test_grug_hash.cpp LIBS grug_core)
grug_add_gtest(test_grug_hash_exhaustive SOURCES test_grug_hash_exhaustive.cpp
  LIBS grug_core Threads::Threads LABELS full)
grug_add_gtest(test_grug_projection SOURCES test_grug_projection.cpp LIBS grug_core)
target_compile_options(test_grug_projection PRIVATE -ffp-contract=off) # as the firmware
grug_add_gtest(test_hash_cache SOURCES test_hash_cache.cpp LIBS grug_core)
grug_add_gtest(test_grug_isa SOURCES test_grug_isa.cpp LIBS grug_core)

grug_apply_timeouts()
