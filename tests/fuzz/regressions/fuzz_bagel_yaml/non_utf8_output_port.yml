nodes:
  - type: INPUT
    outputs:
    - ±
    id