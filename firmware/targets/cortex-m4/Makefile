# make -C firmware/targets/cortex-m4 report: builds the image and the recorded
# scenario in the repository's build (BUILD, default build) and runs report.sh.
BUILD ?= ../../../build

.PHONY: report
report:
	cmake --build $(BUILD) --target fw-cortex-m4-report
