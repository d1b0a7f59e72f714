// The one source of yawscan_test_pch, the target whose precompiled header (GoogleTest and
// GoogleMock) every test binary reuses; it holds no code.
