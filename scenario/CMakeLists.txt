# The scenario layer: "a run" (its configuration, the controller by name, the settled snapshot, the
# fall rule, the audited PSC run). Above model/ and control/ (it may include both; neither includes
# it); the CLI, the ILC trainer and the identification recorder build their runs on it.
bruce_add_library(bruce_scenario)
target_link_libraries(bruce_scenario PUBLIC bruce_model bruce_control bruce_ilc bruce_estimation bruce_common bruce_yaml Eigen3::Eigen)
