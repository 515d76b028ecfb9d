# npm_install.cmake — mflm_npm_ci(NAME SOURCE_DIR OUT_VAR): installs the packages a pinned
# package-lock.json names (npm ci) into the build tree at configure time, again only when it or
# package.json changes; OUT_VAR is the folder holding node_modules, or "" with a warning when npm or the
# registry is not there (what needs the packages then says so when used).
function(mflm_npm_ci name source_dir out_var)
  set(dir ${CMAKE_BINARY_DIR}/npm-${name})
  configure_file(${source_dir}/package.json ${dir}/package.json COPYONLY)
  configure_file(${source_dir}/package-lock.json ${dir}/package-lock.json COPYONLY)
  set(stamp ${dir}/node_modules/.mflm-installed)
  file(READ ${dir}/package.json wanted_package)
  file(READ ${dir}/package-lock.json wanted_lock)
  set(wanted "${wanted_package}${wanted_lock}")
  if(EXISTS ${stamp})
    file(READ ${stamp} installed)
    if(installed STREQUAL wanted)
      set(${out_var} ${dir} PARENT_SCOPE)
      return()
    endif()
  endif()
  find_program(MFLM_NPM npm)
  if(NOT MFLM_NPM)
    message(WARNING "npm not found: ${name}'s packages (${source_dir}/package.json) are not installed")
    set(${out_var} "" PARENT_SCOPE)
    return()
  endif()
  message(STATUS "npm ci: ${name} (${source_dir}/package-lock.json)")
  # bounded: an offline machine gives up in about a minute instead of stalling the configure
  execute_process(COMMAND ${MFLM_NPM} ci --no-audit --no-fund --loglevel=error --fetch-retries=1
                          --fetch-timeout=30000
                  WORKING_DIRECTORY ${dir} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err TIMEOUT 300)
  if(NOT rc EQUAL 0)
    message(WARNING "npm ci for ${name} failed (${rc}): ${err}")
    set(${out_var} "" PARENT_SCOPE)
    return()
  endif()
  file(WRITE ${stamp} "${wanted}")
  set(${out_var} ${dir} PARENT_SCOPE)
endfunction()
