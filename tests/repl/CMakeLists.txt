# REPL transcripts: every tests/repl/*.session is a piped session with its
# expected output (tests/repl/run.py), plus one session in a real terminal.
file(GLOB repl_transcripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.session)
foreach(t ${repl_transcripts})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME repl/${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run.py $<TARGET_FILE:csgc> ${t})
endforeach()
add_test(NAME repl/terminal COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/terminal.py $<TARGET_FILE:csgc>)
