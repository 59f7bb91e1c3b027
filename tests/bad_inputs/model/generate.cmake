# Writes the robot models of the model bad-input cases into OUT at test time (large or derived
# models are not committed): chains of 10000 links and of 5000 fixed links, the project Panda
# with malformed collision radii and with a visual-only link, and a FIFO given as a URDF.
# Usage: cmake -DOUT=DIR -DPANDA=configs/robots/panda/panda.urdf -P generate.cmake
file(MAKE_DIRECTORY "${OUT}")

# A chain of N links, each with a small box; the first 7 joints are revolute (named as the
# Panda's, so the default limits file matches), the rest fixed. Written in blocks of 100 lines:
# appending to one long CMake string would copy it every time.
function(write_chain file n)
  set(path "${OUT}/${file}")
  file(WRITE "${path}" "<robot name=\"chain\">\n")
  math(EXPR last "${n} - 1")
  set(block "")
  foreach(i RANGE 0 ${last})
    string(APPEND block "<link name=\"l${i}\"><collision><geometry><box size=\"0.01 0.01 0.01\"/>"
                        "</geometry></collision></link>\n")
    if(i GREATER 0)
      math(EXPR p "${i} - 1")
      if(i LESS_EQUAL 7)
        string(APPEND block "<joint name=\"panda_joint${i}\" type=\"revolute\"><parent link=\"l${p}\"/>"
                            "<child link=\"l${i}\"/><limit lower=\"-3\" upper=\"3\" velocity=\"2\" effort=\"1\"/></joint>\n")
      else()
        string(APPEND block "<joint name=\"f${i}\" type=\"fixed\"><parent link=\"l${p}\"/>"
                            "<child link=\"l${i}\"/></joint>\n")
      endif()
    endif()
    math(EXPR in_block "${i} % 100")
    if(in_block EQUAL 99 OR i EQUAL last)
      file(APPEND "${path}" "${block}")
      set(block "")
    endif()
  endforeach()
  file(APPEND "${path}" "</robot>\n")
endfunction()
write_chain(links_10000.urdf 10000)
write_chain(fixed_5000.urdf 5008)

# The project Panda with every collision radius "nan" (urdfdom would drop those elements).
file(READ "${PANDA}" panda)
string(REGEX REPLACE "radius=\"[0-9.]+\"" "radius=\"nan\"" nan_panda "${panda}")
file(WRITE "${OUT}/panda_nan_radius.urdf" "${nan_panda}")
# ... with a visual but no collision on panda_link8 (which has no geometry).
string(REPLACE "<link name=\"panda_link8\"/>"
       "<link name=\"panda_link8\"><visual><geometry><sphere radius=\"0.05\"/></geometry></visual></link>"
       visual_panda "${panda}")
if(visual_panda STREQUAL panda)
  message(FATAL_ERROR "panda_link8 not found in ${PANDA}")
endif()
file(WRITE "${OUT}/panda_visual_link8.urdf" "${visual_panda}")

file(REMOVE "${OUT}/fifo.urdf")
execute_process(COMMAND mkfifo "${OUT}/fifo.urdf" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "mkfifo failed")
endif()
