// SPDX-License-Identifier: MIT
// The smallest application: start-up and exit. Its flash is the baseline
// that mcu_cascade.cpp's figure is taken against (what the cascade adds).
int main() { return 0; }
