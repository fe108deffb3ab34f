# rdip::es — evolution strategies on a parameter vector (Salimans et al. 2017): the fine-tuning
# of a policy on its closed-loop return (rdip-lab finetune).
add_library(rdip_es es.cpp)
add_library(rdip::es ALIAS rdip_es)
target_include_directories(rdip_es PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_es PUBLIC rdip::nn rdip::core)
find_package(Threads REQUIRED)
target_link_libraries(rdip_es PRIVATE Threads::Threads)

rdip_add_test(es_test SOURCES es_test.cpp LIBS rdip::es)
