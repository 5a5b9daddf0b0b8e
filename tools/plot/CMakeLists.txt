# Python plotting tools: copied into the build's bin/ as executables without the .py, with the
# shebang pointed at FEMDEM_PLOT_PYTHON (an interpreter that has numpy, matplotlib and h5py).
if(EXISTS /usr/bin/python3)
  set(_femdem_plot_python_default /usr/bin/python3)
else()
  find_program(_femdem_plot_python_default NAMES python3 python)
endif()
set(FEMDEM_PLOT_PYTHON "${_femdem_plot_python_default}" CACHE FILEPATH
    "Python interpreter of the plotting tools (needs numpy, matplotlib, h5py)")

if(CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  set(FEMDEM_PLOT_BIN_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
else()
  set(FEMDEM_PLOT_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
endif()

# tool name -> source file
set(_femdem_plot_tools
    "dem-draw=dem_draw.py"
    "rev-plot-biaxial=rev_plot_biaxial.py"
    "make-rev-figures=make_rev_figures.sh"
    "fem-plot-map=fem_plot_map.py"
    "plot-newton=plot_newton.py"
    "plot-error-time=plot_error_time.py"
    "make-all-figures=make_all_figures.sh"
    # the module the Python tools import (found beside them: Python puts a script's folder first)
    "femdem_plot_files.py=femdem_plot_files.py")
set(FEMDEM_PLOT_TOOLS "")
foreach(entry ${_femdem_plot_tools})
  string(REPLACE "=" ";" pair ${entry})
  list(GET pair 0 tool)
  list(GET pair 1 source)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  file(READ ${src} content)
  if(source MATCHES "\\.py$")
    string(REGEX REPLACE "^#![^\n]*" "#!${FEMDEM_PLOT_PYTHON}" content "${content}")
  endif()
  # Rewritten only when the content changes (no variable substitution); CMake re-runs when
  # the source changes.
  set(dest ${FEMDEM_PLOT_BIN_DIR}/${tool})
  set(old_content "")
  if(EXISTS ${dest})
    file(READ ${dest} old_content)
  endif()
  if(NOT old_content STREQUAL content)
    file(WRITE ${dest} "${content}")
  endif()
  file(CHMOD ${dest} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE
       GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
  install(PROGRAMS ${FEMDEM_PLOT_BIN_DIR}/${tool} DESTINATION bin)
  list(APPEND FEMDEM_PLOT_TOOLS ${tool})
endforeach()
set(FEMDEM_PLOT_TOOLS ${FEMDEM_PLOT_TOOLS} CACHE INTERNAL "plotting tools in the build's bin/")
set(FEMDEM_PLOT_BIN_DIR ${FEMDEM_PLOT_BIN_DIR} CACHE INTERNAL "where the plotting tools are")

# Does the interpreter have what the tools import? (The tests are skipped if not.)
execute_process(COMMAND ${FEMDEM_PLOT_PYTHON} -c "import numpy, matplotlib, h5py"
                RESULT_VARIABLE _femdem_plot_python_rc OUTPUT_QUIET ERROR_QUIET)
if(_femdem_plot_python_rc EQUAL 0)
  set(FEMDEM_PLOT_PYTHON_OK ON CACHE INTERNAL "")
else()
  set(FEMDEM_PLOT_PYTHON_OK OFF CACHE INTERNAL "")
  message(STATUS "femdem plot tools: ${FEMDEM_PLOT_PYTHON} lacks numpy/matplotlib/h5py; "
                 "set FEMDEM_PLOT_PYTHON (plot tests skipped)")
endif()
