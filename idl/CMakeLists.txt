# Generates the C++ types of every topic from the IDL at build time (never committed), with their
# XTypes type objects (-typeobject), which the participant announces in discovery, so generic DDS
# tools (Fast DDS Monitor, the DDS recorder, dynamic-type readers) discover the types on the wire.
set(TENTACLE_IDL header emg control actuation detection tentacle haptics calibration health)
set(gen_dir ${CMAKE_BINARY_DIR}/generated/tentacle_msgs)
file(MAKE_DIRECTORY ${gen_dir})

set(all_idl)
foreach(name ${TENTACLE_IDL})
  list(APPEND all_idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
endforeach()

set(gen_srcs)
foreach(name ${TENTACLE_IDL})
  set(outs ${gen_dir}/${name}.h ${gen_dir}/${name}.cxx
           ${gen_dir}/${name}PubSubTypes.h ${gen_dir}/${name}PubSubTypes.cxx
           ${gen_dir}/${name}TypeObject.h ${gen_dir}/${name}TypeObject.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${FASTDDSGEN} -cs -replace -typeobject -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${gen_dir}
            ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl > ${gen_dir}/${name}.log
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl ${CMAKE_CURRENT_SOURCE_DIR}/header.idl
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND gen_srcs ${gen_dir}/${name}.cxx ${gen_dir}/${name}PubSubTypes.cxx
                       ${gen_dir}/${name}TypeObject.cxx)
endforeach()

# The transport's MsgTraits (each topic type with its PubSubType) and the topic catalog (each
# topic with its type name and schema), from the same IDL.
set(msg_traits ${gen_dir}/tentacle/transport/msg_traits.h)
set(catalog_dir ${CMAKE_BINARY_DIR}/generated/tentacle_catalog)
set(topic_catalog ${catalog_dir}/tentacle/msg/topic_catalog.h)
file(MAKE_DIRECTORY ${gen_dir}/tentacle/transport ${catalog_dir}/tentacle/msg)
add_custom_command(
  OUTPUT ${msg_traits} ${topic_catalog}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${msg_traits} -DCATALOG=${topic_catalog}
          "-DIDL_FILES=${all_idl}" -P ${PROJECT_SOURCE_DIR}/cmake/GenerateMsgTraits.cmake
  DEPENDS ${all_idl} ${PROJECT_SOURCE_DIR}/cmake/GenerateMsgTraits.cmake
  COMMENT "msg_traits.h and topic_catalog.h from ${TENTACLE_IDL}"
  VERBATIM)

add_library(tentacle_msgs STATIC ${gen_srcs} ${msg_traits})
add_library(tentacle::msgs ALIAS tentacle_msgs)
target_include_directories(tentacle_msgs SYSTEM PUBLIC ${gen_dir})
target_link_libraries(tentacle_msgs PUBLIC fastcdr fastrtps)
# Generated code: not ours to warn about.
target_compile_options(tentacle_msgs PRIVATE -w)
set_target_properties(tentacle_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The catalog alone, for code that needs the topics and schemas but no DDS (libs/recording).
add_custom_target(tentacle_topic_catalog_header DEPENDS ${topic_catalog})
add_library(tentacle_topic_catalog INTERFACE)
add_library(tentacle::topic_catalog ALIAS tentacle_topic_catalog)
target_include_directories(tentacle_topic_catalog SYSTEM INTERFACE ${catalog_dir})
add_dependencies(tentacle_topic_catalog tentacle_topic_catalog_header)
target_link_libraries(tentacle_msgs PUBLIC tentacle_topic_catalog)
