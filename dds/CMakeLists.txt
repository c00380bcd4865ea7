# canyon_dds: the DDS types (dds/idl, compiled by fastddsgen at build time into the build tree),
# their QoS, the transports (dds/profiles), and the conversions to and from the library types.
# The only user of Fast DDS (DESIGN.md). Solutions come as the method vocabulary's fixes
# (canyon::methods): the transport needs no solver (docs/decisions/0011).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(CANYON_FASTDDSGEN fastddsgen REQUIRED)

# fastddsgen -typeros2: struct canyon::msg::S is registered as "canyon::msg::dds_::S_", the
# ROS 2 mapping (docs/dds.md). One run generates every file; they land in
# <build>/dds/generated/canyon/msg and are included as "canyon/msg/RawEpoch.h".
set(CANYON_DDS_IDL_NAMES Common RawEpoch NavData Solution ServerStatus)
set(CANYON_DDS_GENERATED_ROOT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(CANYON_DDS_GENERATED_DIR ${CANYON_DDS_GENERATED_ROOT}/canyon/msg)
set(CANYON_DDS_IDL_FILES "")
set(CANYON_DDS_GENERATED_SOURCES "")
set(CANYON_DDS_GENERATED_FILES "")
foreach(name ${CANYON_DDS_IDL_NAMES})
  list(APPEND CANYON_DDS_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/${name}.idl)
  list(APPEND CANYON_DDS_GENERATED_SOURCES
       ${CANYON_DDS_GENERATED_DIR}/${name}.cxx
       ${CANYON_DDS_GENERATED_DIR}/${name}PubSubTypes.cxx)
  list(APPEND CANYON_DDS_GENERATED_FILES
       ${CANYON_DDS_GENERATED_DIR}/${name}.cxx
       ${CANYON_DDS_GENERATED_DIR}/${name}.h
       ${CANYON_DDS_GENERATED_DIR}/${name}PubSubTypes.cxx
       ${CANYON_DDS_GENERATED_DIR}/${name}PubSubTypes.h)
endforeach()
add_custom_command(
  OUTPUT ${CANYON_DDS_GENERATED_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CANYON_DDS_GENERATED_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen-tmp
  COMMAND ${CANYON_FASTDDSGEN} -typeros2 -replace -cs
          -d ${CANYON_DDS_GENERATED_DIR}
          -t ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen-tmp
          -I ${CMAKE_CURRENT_SOURCE_DIR}/idl
          ${CANYON_DDS_IDL_FILES}
  DEPENDS ${CANYON_DDS_IDL_FILES}
  COMMENT "fastddsgen: canyon::msg types from dds/idl"
  VERBATIM)
# Generated code is eProsima's style, not ours: no warnings from it.
set_source_files_properties(${CANYON_DDS_GENERATED_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")

file(GLOB CANYON_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(canyon_dds ${CANYON_DDS_SOURCES} ${CANYON_DDS_GENERATED_SOURCES})
add_library(canyon::dds ALIAS canyon_dds)
target_include_directories(canyon_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(canyon_dds SYSTEM PUBLIC ${CANYON_DDS_GENERATED_ROOT})
target_link_libraries(canyon_dds PUBLIC canyon::gnss canyon::methods fastrtps fastcdr)
# Where the shipped XML profiles are (dds/profiles), for programs and tests that load them.
target_compile_definitions(canyon_dds PUBLIC
  CANYON_DDS_PROFILES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/profiles")
