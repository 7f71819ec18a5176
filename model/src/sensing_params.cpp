#include "bruce/model/sensing_params.hpp"

#include "bruce/common/yaml_reader.hpp"

namespace bruce::model {

SensingParams loadSensingParams(const std::string& path) {
  SensingParams s;
  s.source = path;
  YamlMap top = YamlMap::loadFile(path);
  if (auto m = top.optionalMap("actuator_sensors")) {
    ActuatorSensorParams& a = s.sensors.actuator;
    a.encoder_bits = static_cast<int>(m->integer("encoder_bits", a.encoder_bits, 1, 32));
    a.gear_ratio = m->positive("gear_ratio", a.gear_ratio);
    a.sigma_rate = m->number("sigma_rate", a.sigma_rate, 0);
    a.torque_constant = m->positive("torque_constant", a.torque_constant);
    a.sigma_current = m->number("sigma_current", a.sigma_current, 0);
    a.filter_alpha = m->positive("filter_alpha", a.filter_alpha, 1.0);
    m->finish();
  }
  if (auto m = top.optionalMap("imu")) {
    ImuParams& i = s.sensors.imu;
    i.gyro_noise_density = m->number("gyro_noise_density", i.gyro_noise_density, 0);
    i.gyro_bias_initial = m->number("gyro_bias_initial", i.gyro_bias_initial, 0);
    i.gyro_bias_walk = m->number("gyro_bias_walk", i.gyro_bias_walk, 0);
    i.accel_noise_density = m->number("accel_noise_density", i.accel_noise_density, 0);
    i.accel_bias_initial = m->number("accel_bias_initial", i.accel_bias_initial, 0);
    i.accel_bias_walk = m->number("accel_bias_walk", i.accel_bias_walk, 0);
    i.filter_kp = m->number("filter_kp", i.filter_kp, 0);
    i.filter_ki = m->number("filter_ki", i.filter_ki, 0);
    i.mounting_roll = m->number("mounting_roll", i.mounting_roll, -0.5, 0.5);
    i.mounting_pitch = m->number("mounting_pitch", i.mounting_pitch, -0.5, 0.5);
    m->finish();
  }
  if (auto m = top.optionalMap("foot_switches")) {
    FootSwitchParams& f = s.sensors.foot_switch;
    f.threshold = m->number("threshold", f.threshold, 0);
    f.chatter_duration = m->number("chatter_duration", f.chatter_duration, 0, 1.0);
    f.chatter_probability = m->number("chatter_probability", f.chatter_probability, 0, 1);
    m->finish();
  }
  if (auto m = top.optionalMap("actuators")) {
    ActuatorModelParams& a = s.actuators;
    a.delay_ticks = static_cast<int>(m->integer("delay_ticks", a.delay_ticks, 0, 100));
    a.current_limit = m->positive("current_limit", a.current_limit);
    a.torque_constant = m->positive("torque_constant", a.torque_constant);
    a.hip_differential = m->boolean("hip_differential", a.hip_differential);
    m->finish();
  }
  s.sensors.dt = top.positive("dt", s.sensors.dt, 0.1);
  top.finish();
  return s;
}

}  // namespace bruce::model
