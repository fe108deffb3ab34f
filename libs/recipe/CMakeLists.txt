# rdip::recipe — making a policy for a rig (rdip make-policy, issue 28): the stages (TQC with the
# catch in the loop, DAgger of the catch, evolution strategies), candidates scored against the
# bar on the plant's parameters, the budget's plan, resume.
add_library(rdip_recipe options.cpp candidate.cpp state.cpp plan.cpp tqc_stage.cpp tqc_runner.cpp dagger_stage.cpp planner_stage.cpp es_stage.cpp
            report.cpp spread.cpp recipe.cpp)
add_library(rdip::recipe ALIAS rdip_recipe)
target_include_directories(rdip_recipe PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_recipe PUBLIC rdip::eval rdip::policy rdip::core rdip::trainer
                      PRIVATE nlohmann_json::nlohmann_json rdip::teacher rdip::tqc rdip::es rdip::policy_onnx Threads::Threads)

rdip_add_test(recipe_test SOURCES recipe_test.cpp LIBS rdip::recipe rdip::test_util TIMEOUT 600
              RESOURCE_LOCK cpu_heavy)
