# drivers: transports, device codecs/drivers/emulators, and the simulated subject. Each folder one library.
add_subdirectory(transport)
add_subdirectory(cyberglove)
add_subdirectory(gypsy)
add_subdirectory(sim)
