# filled in by the flow_service work
