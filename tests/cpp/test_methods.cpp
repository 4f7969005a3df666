// SPDX-License-Identifier: MIT
// The registry of the methods (include/sidiff/methods.hpp): one list of all
// of them, the nine of this release at stable enum values (a new method comes
// after them), one estimate type, the texts that list the methods derived
// from it.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <type_traits>

#include <sidiff/methods.hpp>

using sidiff::Method;

TEST_CASE("methods: the registry lists the cascade and the eight baselines, values stable", "[methods]") {
  // At least the nine below, at their values: a method added later takes the next value.
  CHECK(sidiff::kMethodCount >= 9);
  CHECK(sidiff::baselines::kMethodCount == sidiff::kMethodCount - 1);  // all but the cascade
  // The baselines' values predate the cascade's registration (Python METHODS order).
  CHECK(static_cast<int>(Method::explicit_euler) == 0);
  CHECK(static_cast<int>(Method::implicit_euler) == 1);
  CHECK(static_cast<int>(Method::levant2) == 2);
  CHECK(static_cast<int>(Method::hgo) == 3);
  CHECK(static_cast<int>(Method::kalman) == 4);
  CHECK(static_cast<int>(Method::lowpass_diff) == 5);
  CHECK(static_cast<int>(Method::foaw) == 6);
  CHECK(static_cast<int>(Method::cascade) == 7);
  CHECK(static_cast<int>(Method::kalman_bank) == 8);
  for (int i = 0; i < sidiff::kMethodCount; ++i) {
    Method m = Method::foaw;
    REQUIRE(sidiff::parse_method(sidiff::to_string(static_cast<Method>(i)), m));
    CHECK(static_cast<int>(m) == i);
    CHECK(std::string(sidiff::summary(m)).size() > 10);
  }
}

TEST_CASE("methods: the invalid_method status text is the registry's list", "[methods]") {
  CHECK(std::string(sidiff::range_text(sidiff::Status::invalid_method)) == sidiff::method_list());
}

TEST_CASE("methods: every method has defaults(h), validates them and steps into the one Estimate", "[methods]") {
  int seen = 0, by_params = 0;
  sidiff::for_each_method([&](auto tag) {
    using Tag = decltype(tag);
    using D = typename Tag::template type<double>;
    static_assert(std::is_same<typename D::estimate_type, sidiff::Estimate<double>>::value,
                  "every method returns sidiff::Estimate");
    const typename Tag::config_type c = Tag::config_type::defaults(0.01);
    CHECK(c.h_s == 0.01);
    D d;
    INFO(sidiff::to_string(Tag::method));
    REQUIRE(d.configure(c).ok());
    sidiff::Estimate<double> e;
    for (int k = 0; k < 3000; ++k) e = d.step(1.0 + 0.5 * 0.01 * k);  // a ramp of slope 0.5
    CHECK(e.valid);
    CHECK(std::fabs(e.velocity() - 0.5) < 0.05);
    CHECK(std::fabs(e.position() - e.z1_a) == 0.0);
    ++seen;
    by_params += Tag::by_params ? 1 : 0;
  });
  CHECK(seen == sidiff::kMethodCount);
  CHECK(by_params == sidiff::baselines::kMethodCount);
}
