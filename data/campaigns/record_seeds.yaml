# Identification over many synthetic logs: `bruce record` with 20 seeds (sensor noise and
# excitation phases), drawn from the campaign seed (an "integers" axis). The table holds each
# recording's summary; fit them with `bruce identify --log` per case folder.
name: record-seeds
command: record
seed: 14
axes:
  seed: {integers: [0, 1000000], count: 20}
