#define BOOST_TEST_MODULE eigen_band
#include <boost/test/unit_test.hpp>
BOOST_AUTO_TEST_CASE(placeholder_compiles) { BOOST_TEST(1 + 1 == 2); }
