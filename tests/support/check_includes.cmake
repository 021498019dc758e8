# Fails when a file under DIR includes a header whose name does not match ALLOW (a regex), e.g.
# algo/ only the C++ library, Eigen and algo; cuda/ also the CUDA toolkit but nothing of app/, hal/,
# board/. ROOM names DIR in the messages. With DENY (a regex) the rule is a deny list instead, for
# rooms that may use any system header (hal/: Linux, Aravis, libuvc): an include is bad only when
# it matches DENY or is a quoted path with a folder ("run/loop.h", "../x.h"), unless it matches ALLOW.
#   cmake -DDIR=<folder> -DALLOW=<regex> [-DDENY=<regex>] -DROOM=<name> -P check_includes.cmake
file(GLOB_RECURSE files "${DIR}/*.h" "${DIR}/*.hpp" "${DIR}/*.cuh" "${DIR}/*.cpp" "${DIR}/*.cc" "${DIR}/*.cu")
list(LENGTH files n_files)
if(n_files EQUAL 0)
  message(FATAL_ERROR "no sources found under ${DIR}")
endif()
set(bad "")
foreach(f IN LISTS files)
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include")
  foreach(l IN LISTS lines)
    string(REGEX MATCH "([<\"])([^>\"]+)[>\"]" _m "${l}")
    set(delim "${CMAKE_MATCH_1}")
    set(h "${CMAKE_MATCH_2}")
    if(h MATCHES "${ALLOW}")
      continue()
    elseif(NOT DEFINED DENY OR h MATCHES "${DENY}" OR (delim STREQUAL "\"" AND h MATCHES "/"))
      list(APPEND bad "${f}: ${h}")
    endif()
  endforeach()
endforeach()
if(bad)
  string(REPLACE ";" "\n" bad "${bad}")
  message(FATAL_ERROR "${ROOM} includes headers it may not:\n${bad}")
endif()
message(STATUS "${ROOM} includes: only what it may (${n_files} files checked)")
