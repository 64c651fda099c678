"""The robot's CAN FD bus on the host: the layout and protocol numbers read from
can/exemplar.dbc (layout), candump log decoding (decode), the worst-case bus load
(bus_load), the block-transfer plan upload (upload), and the benches (bench, fw_bench)."""
