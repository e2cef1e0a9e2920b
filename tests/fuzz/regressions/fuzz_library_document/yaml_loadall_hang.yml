# bblib library documeny (doc   - 彏挌: topology_0
      , fromNodeOutpoutcoutIdx: 0, toNodeId: 14, toNodeIn构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构构putIdx: 0, weight:# bblib library document (docs/library_format.md)
casebases:
  - 0.5}
          nodes( 