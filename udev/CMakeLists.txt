# udev rules; see udev/README section in the top README.
