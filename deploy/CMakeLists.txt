# The installed layout and the Debian package (docs/deploy.md):
#   cmake --build build --target package   → build/afeis_<version>_<arch>.deb
# /usr/bin/afeis; the data directory /usr/share/afeis laid out as the source
# tree (models/, keymaps/, recognition/synth/scripts/, deploy/security/), so
# that data_dir() (afeis/common/data_dir.hpp) and the relative paths of the
# launch sets and configs resolve there as they do in the tree; the files an
# engineer edits in /etc/afeis (conffiles), reached from the data directory's
# deploy/ through symlinks; the systemd units in /lib/systemd/system.
# Absolute destinations: these rules are the package's, not a general install.
set(_data share/afeis)
set(_etc /etc/afeis)

install(TARGETS afeis RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/models/gestures.afm DESTINATION ${_data}/models)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/keymaps DESTINATION ${_data})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/recognition/synth/scripts DESTINATION ${_data}/recognition/synth)
# The paper's tasks as golden programs: afeis trials signs them (docs/field-trials.md).
file(GLOB _tasks ${PROJECT_SOURCE_DIR}/tests/interpreter/golden/task*.afeis)
install(FILES ${_tasks} DESTINATION ${_data}/tests/interpreter/golden)
install(PROGRAMS security/afeis-security.sh DESTINATION ${_data}/deploy/security)
install(FILES security/governance.xml DESTINATION ${_data}/deploy/security)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/deploy.md DESTINATION share/doc/afeis)

# /etc/afeis: the QoS profiles, the launch sets, the services' configs, the
# units' environment, and the vehicle instance afeis@vehicle-1's settings.
file(GLOB _launch_sets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.yaml)
install(FILES afeis-profiles.xml ${_launch_sets} systemd/afeis.env DESTINATION ${_etc})
install(DIRECTORY config DESTINATION ${_etc})
install(FILES config/vehicle.yaml DESTINATION ${_etc}/vehicles RENAME vehicle-1.yaml)

# Every file in /etc/afeis is a conffile: dpkg keeps the engineer's edits on
# upgrade (CPack lists none by itself).
file(GLOB _configs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/*.yaml)
set(_conffiles ${_etc}/afeis-profiles.xml ${_etc}/afeis.env ${_etc}/vehicles/vehicle-1.yaml)
foreach(_f ${_launch_sets} ${_configs})
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${_f})
  list(APPEND _conffiles ${_etc}/${_rel})
endforeach()
list(JOIN _conffiles "\n" _conffiles_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/conffiles "${_conffiles_text}\n")

# The data directory's deploy/ entries that are /etc/afeis's files.
set(_links ${CMAKE_CURRENT_BINARY_DIR}/etc-links)
file(MAKE_DIRECTORY ${_links})
set(_linked afeis-profiles.xml config)
foreach(_f ${_launch_sets})
  get_filename_component(_name ${_f} NAME)
  list(APPEND _linked ${_name})
endforeach()
foreach(_name ${_linked})
  file(CREATE_LINK ${_etc}/${_name} ${_links}/${_name} SYMBOLIC)
  install(FILES ${_links}/${_name} DESTINATION ${_data}/deploy)
endforeach()

file(GLOB _units CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/systemd/*.service
     ${CMAKE_CURRENT_SOURCE_DIR}/systemd/*.target)
install(FILES ${_units} DESTINATION /lib/systemd/system)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME afeis)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "AFEIS over DDS maintainers <root@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "gesture-programmed underwater robots over DDS")
set(CPACK_PACKAGE_DESCRIPTION "A diver programs an underwater robot with hand gestures: the recognizer, \
interpreter, vehicle and console services on Fast DDS, the shipped model and keymaps, systemd units.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# The libraries' packages from dpkg-shlibdeps; besides: the openssl command
# (afeis security), adduser (postinst), fastdds (the discovery server of the
# launch sets and afeis-discovery.service). The camera's GStreamer plugins
# (BlueROV2's RTP/H.264) and OpenCV's highgui (the window of `afeis collect`,
# which without it guides on the console) are loaded at run time:
# recommended, as apt installs.
set(_afeis_depends "openssl, adduser, fastdds-tools")
if(NOT CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${_afeis_depends}")
else()
  # dpkg-shlibdeps finds a library's package through the host's dpkg, which
  # knows no arm64 library (they are in the sysroot, extracted without a dpkg
  # database). Instead, at package time (cpack), the program's NEEDED
  # libraries are looked up in the shlibs entries of the sysroot's packages,
  # which deploy/build-arm64.sh keeps in AFEIS_CROSS_SHLIBS: the entries
  # dpkg-shlibdeps itself would use where a package has no symbols file.
  set(AFEIS_CROSS_SHLIBS "${CMAKE_SYSROOT}/.afeis-shlibs" CACHE FILEPATH
      "the shlibs entries of the target's library packages (cross-built packages' Depends)")
  find_program(AFEIS_READELF NAMES ${CMAKE_READELF} readelf REQUIRED)
  configure_file(cross-depends.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cross-depends.cmake.gen @ONLY)
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/cross-depends.cmake
       INPUT ${CMAKE_CURRENT_BINARY_DIR}/cross-depends.cmake.gen)
  set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_BINARY_DIR}/cross-depends.cmake)
endif()
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "gstreamer1.0-plugins-good, gstreamer1.0-plugins-bad, gstreamer1.0-libav, libopencv-highgui406")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/conffiles ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The architecture: a toolchain file may set it; cross-compiling, it follows
# the target processor; otherwise CPack asks dpkg (this machine's).
if(NOT CPACK_DEBIAN_PACKAGE_ARCHITECTURE AND CMAKE_CROSSCOMPILING)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|amd64)$")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
  endif()
endif()
include(CPack)
