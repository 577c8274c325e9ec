# firmware/seqdiag: acl.log -> sequence diagram (SVG), for `marca seqdiag`.
# Host tool only; reads messages with the project's codec (marca::acl).
add_library(marca_seqdiag STATIC src/seqdiag.cpp)
add_library(marca::seqdiag ALIAS marca_seqdiag)
target_include_directories(marca_seqdiag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_seqdiag PRIVATE marca::acl)
marca_defaults(marca_seqdiag STRICT)
