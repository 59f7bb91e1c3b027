#include "test_support.hpp"
int main(){}
