# The kernel-side channel filter on an LCM receive socket (lcm_channel_filter.h): hand-written,
# not generated (lcmtypes/ holds only what lcm-gen makes); shared by exemplar-fw and exemplar-sim.
add_library(exemplar_lcm_filter STATIC lcm_channel_filter.c)
target_include_directories(exemplar_lcm_filter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(exemplar_lcm_filter PRIVATE -Wall -Wextra -Werror)
set_target_properties(exemplar_lcm_filter PROPERTIES POSITION_INDEPENDENT_CODE ON)
