$schema: "https://json-schema.org/draft/2020-12/schema"
$id: reservoir.schema.yaml
title: reservoir block (to be completed by the reservoir stage)
type: object
