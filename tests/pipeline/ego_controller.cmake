# The replay ego: metrics (no SUMO), the gap-opening controller on pure-logic fixtures and the FakeSimulator, and a
# scripted cut-in in real SUMO (labelled sumo: libsumo is a process-wide singleton, one test per process).
actseq_test(test_pipeline_ego_metrics SOURCES test_ego_metrics.cpp DEPS actseq::pipeline)
if(TARGET actseq::pipeline_sim)
  actseq_test(test_pipeline_ego_controller SOURCES test_ego_controller.cpp DEPS actseq::pipeline_sim)
  actseq_test(test_pipeline_ego_sumo SOURCES test_ego_sumo.cpp DEPS actseq::pipeline_sim actseq::map LABELS sumo)
  target_compile_definitions(test_pipeline_ego_sumo PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
endif()
