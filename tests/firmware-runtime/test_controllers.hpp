#pragma once
// Small, valid controllers for blob tests. The numbers are arbitrary but exercise every section
// kind, negative exponents, negative zero and the smallest normal float (subnormals are
// rejected: coefficient_blob.hpp, kSubnormalFloat).
#include "nanoservo/control/coefficients.hpp"

namespace nanoservo::test {

inline ControllerF32 sample_controller_f32() {
  ControllerF32 c;
  c.k.section_count = 3;
  c.k.sections[0] = {SectionKind::kBiquad, {0.5F, -1.0F, 0.49F, -1.99F, 0.9901F}};
  c.k.sections[1] = {SectionKind::kDelta1, {1.0F, 2.5e-7F, 2.5e-7F, 0.0F, 0.0F}};
  c.k.sections[2] = {SectionKind::kDelta2, {1.0F, -0.0F, 1.17549435e-38F, 2.4674e-4F, 2.4674e-4F}};
  c.internal_model.section_count = 1;
  c.internal_model.sections[0] = {SectionKind::kDelta2, {1.0F, 0.1F, 0.2F, 2.4674e-4F, 2.4674e-4F}};
  c.theta1.section_count = 2;
  c.theta1.sections[0] = {SectionKind::kBiquad, {0.1F, 0.2F, 0.1F, -1.5F, 0.6F}};
  c.theta1.sections[1] = {SectionKind::kBiquad, {0.3F, 0.0F, -0.3F, -1.2F, 0.4F}};
  c.theta2.section_count = 8;
  for (std::size_t i = 0; i < kMaxSections; ++i) {
    const float x = static_cast<float>(i + 1);
    c.theta2.sections[i] = {SectionKind::kBiquad, {x, -x, x * 0.5F, -1.0F / x, 0.25F / x}};
  }
  c.theta2_wp.section_count = 0;
  c.sigma1_v = 0.0F;
  c.sigma2_v = 6.75F;
  c.sample_rate_hz = 20000.0F;
  return c;
}

inline ControllerQ31 sample_controller_q31() {
  ControllerQ31 c;
  c.k.section_count = 2;
  c.k.sections[0] = {SectionKind::kBiquad,
                     {1073741824, -2147483647, 1052266988, -2136746229, 1063004405},
                     {1, 1, 1, 1, 1}};
  c.k.sections[1] = {
      SectionKind::kDelta1, {2147483647, 1152921, 1152921, 0, 0}, {0, -21, -21, 0, 0}};
  c.internal_model.section_count = 1;
  c.internal_model.sections[0] = {
      SectionKind::kDelta2, {1073741824, 5, -7, 1084950135, 1084950135}, {1, 0, 0, -11, -11}};
  c.theta1.section_count = 1;
  c.theta1.sections[0] = {SectionKind::kBiquad, {1, 2, 3, 4, 5}, {0, 0, 0, 0, 0}};
  c.theta2.section_count = 1;
  c.theta2.sections[0] = {SectionKind::kBiquad, {6, 7, 8, 9, 10}, {8, 8, 8, 8, 8}};
  c.theta2_wp.section_count = 1;
  c.theta2_wp.sections[0] = {SectionKind::kDelta2, {-1, -2, -3, -4, -5}, {2, -3, -56, -5, 0}};
  c.sigma1_v = -1.0F;
  c.sigma2_v = 6.75F;
  c.sample_rate_hz = 20000.0F;
  c.scaling = {256.0F, 0.5F, 16.0F};
  return c;
}

}  // namespace nanoservo::test
