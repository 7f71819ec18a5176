// data/bruce/sensing.yaml: the shipped file states exactly the built-in defaults, and bad input is
// an error naming the file and the key.
#include "bruce/common/error.hpp"
#include "bruce/model/sensing_params.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

using bruce::model::loadSensingParams;
using bruce::model::SensingParams;

TEST(SensingParams, ShippedFileIsTheDefaults) {
  const SensingParams s = loadSensingParams(bruce::test::source("data/bruce/sensing.yaml"));
  const SensingParams d;
  EXPECT_EQ(s.sensors.dt, d.sensors.dt);
  EXPECT_EQ(s.sensors.actuator.encoder_bits, d.sensors.actuator.encoder_bits);
  EXPECT_EQ(s.sensors.actuator.gear_ratio, d.sensors.actuator.gear_ratio);
  EXPECT_EQ(s.sensors.actuator.sigma_rate, d.sensors.actuator.sigma_rate);
  EXPECT_EQ(s.sensors.actuator.torque_constant, d.sensors.actuator.torque_constant);
  EXPECT_EQ(s.sensors.actuator.sigma_current, d.sensors.actuator.sigma_current);
  EXPECT_EQ(s.sensors.actuator.filter_alpha, d.sensors.actuator.filter_alpha);
  EXPECT_EQ(s.sensors.imu.gyro_noise_density, d.sensors.imu.gyro_noise_density);
  EXPECT_EQ(s.sensors.imu.gyro_bias_initial, d.sensors.imu.gyro_bias_initial);
  EXPECT_EQ(s.sensors.imu.gyro_bias_walk, d.sensors.imu.gyro_bias_walk);
  EXPECT_EQ(s.sensors.imu.accel_noise_density, d.sensors.imu.accel_noise_density);
  EXPECT_EQ(s.sensors.imu.accel_bias_initial, d.sensors.imu.accel_bias_initial);
  EXPECT_EQ(s.sensors.imu.accel_bias_walk, d.sensors.imu.accel_bias_walk);
  EXPECT_EQ(s.sensors.imu.filter_kp, d.sensors.imu.filter_kp);
  EXPECT_EQ(s.sensors.imu.filter_ki, d.sensors.imu.filter_ki);
  EXPECT_EQ(s.sensors.imu.mounting_roll, d.sensors.imu.mounting_roll);
  EXPECT_EQ(s.sensors.imu.mounting_pitch, d.sensors.imu.mounting_pitch);
  EXPECT_EQ(s.sensors.foot_switch.threshold, d.sensors.foot_switch.threshold);
  EXPECT_EQ(s.sensors.foot_switch.chatter_duration, d.sensors.foot_switch.chatter_duration);
  EXPECT_EQ(s.sensors.foot_switch.chatter_probability, d.sensors.foot_switch.chatter_probability);
  EXPECT_EQ(s.actuators.delay_ticks, d.actuators.delay_ticks);
  EXPECT_EQ(s.actuators.current_limit, d.actuators.current_limit);
  EXPECT_EQ(s.actuators.torque_constant, d.actuators.torque_constant);
  EXPECT_EQ(s.actuators.hip_differential, d.actuators.hip_differential);
}

TEST(SensingParams, BadKeysNameTheFileAndKey) {
  const std::string dir = bruce::test::tempDir("sensing_params");
  auto expectError = [&](const std::string& text, const std::string& key) {
    const std::string path = dir + "/s.yaml";
    std::ofstream(path) << text;
    try {
      loadSensingParams(path);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const bruce::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  };
  expectError("imu: {gyro_noise_densty: 1e-4}\n", "gyro_noise_densty");
  expectError("actuator_sensors: {filter_alpha: 1.5}\n", "actuator_sensors.filter_alpha");
  expectError("foot_switches: {chatter_probability: -0.1}\n", "foot_switches.chatter_probability");
  expectError("actuators: {delay_ticks: -1}\n", "actuators.delay_ticks");
  expectError("dt: 0\n", "dt");
  expectError("imu: {mounting_pitch: 1.0}\n", "imu.mounting_pitch");
}

// The hardware-like runs' sensing (data/bruce/sensing_hardware.yaml, docs/hardware_truth.md): the
// defaults with the IMU mounted 1 deg off in pitch.
TEST(SensingParams, HardwareFileIsTheDefaultsWithTheMountingError) {
  const SensingParams s = loadSensingParams(bruce::test::source("data/bruce/sensing_hardware.yaml"));
  const SensingParams d;
  EXPECT_NEAR(s.sensors.imu.mounting_pitch, 3.14159265358979 / 180, 1e-6);
  EXPECT_EQ(s.sensors.imu.mounting_roll, 0.0);
  EXPECT_EQ(s.sensors.imu.gyro_noise_density, d.sensors.imu.gyro_noise_density);
  EXPECT_EQ(s.sensors.actuator.sigma_current, d.sensors.actuator.sigma_current);
  EXPECT_EQ(s.actuators.delay_ticks, d.actuators.delay_ticks);
}
