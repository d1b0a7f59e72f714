// The one source of yawscan_test_pch, the target whose precompiled header (GoogleTest,
// GoogleMock and the common headers) every test binary reuses; it holds no code.
