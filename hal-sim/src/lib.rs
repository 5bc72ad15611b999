//! Simulated boards for the agents (PWM, direction and enable pins, encoders, clock, CAN port) and
//! the bus transports: an in-process bus with CAN semantics and SocketCAN.
#![forbid(unsafe_code)]
