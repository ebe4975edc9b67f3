# Writes fw_members.h for make_vectors.c on a family: every member's C (fw_l<k>_mpc.c, the
# members named by the family's fw_mpc_config.h), each included on the runtime make_vectors.c
# compiled, and FW_MEMBER_TABLES, their tables in order.
#   cmake -DCONFIG=<controller>/fw_mpc_config.h -DOUT=<dir>/fw_members.h -P family_members.cmake
file(STRINGS ${CONFIG} line REGEX "^#define FW_MPC_FAMILY_MEMBERS \"[^\"]+\"$")
if(NOT line)
  message(FATAL_ERROR "${CONFIG}: no FW_MPC_FAMILY_MEMBERS")
endif()
string(REGEX REPLACE "^#define FW_MPC_FAMILY_MEMBERS \"([^\"]+)\"$" "\\1" members "${line}")
string(REPLACE " " ";" members "${members}")
set(text "/* fw_members.h: the family's members for targets/make_vectors.c (written by\n * targets/family_members.cmake from fw_mpc_config.h; do not edit). */\n")
set(tables "")
foreach(m IN LISTS members)
  # Each member's C defines the runtime's parameters again; the runtime itself is included once.
  string(APPEND text "#undef EMPCC_REAL\n#undef EMPCC_INDEX\n#undef EMPCC_N_THETA\n#include \"${m}_mpc.c\"\n")
  list(APPEND tables "&${m}_tables")
endforeach()
list(JOIN tables ", " tables)
string(APPEND text "#define FW_MEMBER_TABLES ${tables}\n")
file(WRITE ${OUT} "${text}")
